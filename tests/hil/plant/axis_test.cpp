// Step responses of one axis against the analytic solutions of the DC motor equations
//   u = R i + L di/dt + Ke ω,   J ω' = Kt i − b ω − τ_c,
// with the load reflected through the gearbox (J = J_r + J_l/(η N²), b = b_l/(η N²)).
#include "vergence/plant/axis.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vergence::plant {
namespace {

constexpr double kSupply = 24.0;

AxisParams simple_axis() {
  AxisParams p;
  p.name = "test";
  p.motor.resistance_ohm = 2.0;
  p.motor.inductance_h = 0.0;
  p.motor.torque_constant_nm_per_a = 0.025;
  p.motor.back_emf_v_s_per_rad = 0.025;
  p.motor.rotor_inertia_kg_m2 = 1e-6;
  p.bridge.supply_v = kSupply;
  p.gearbox.ratio = 10.0;
  p.load.inertia_kg_m2 = 1e-4;
  p.load.viscous_nm_s_per_rad = 1e-5;
  p.encoder.counts_per_rev = 2000;
  return p;
}

struct Reflected {
  double inertia;
  double viscous;
};

Reflected reflect(const AxisParams& p) {
  const double k = 1.0 / (p.gearbox.efficiency * p.gearbox.ratio * p.gearbox.ratio);
  return {p.motor.rotor_inertia_kg_m2 + p.load.inertia_kg_m2 * k,
          p.motor.viscous_nm_s_per_rad + p.load.viscous_nm_s_per_rad * k};
}

TEST(Axis, FirstOrderStepMatchesAnalyticSolution) {
  const AxisParams p = simple_axis();
  const double dt = 25e-6;
  Axis axis(p, dt, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.5);
  const double v = 0.5 * kSupply;
  const auto [j, b] = reflect(p);
  const double kt = p.motor.torque_constant_nm_per_a;
  const double b_e = b + kt * p.motor.back_emf_v_s_per_rad / p.motor.resistance_ohm;
  const double tau = j / b_e;
  const double w_inf = kt * v / (p.motor.resistance_ohm * b_e);
  for (int k = 1; k <= 1200; ++k) {
    axis.substep();
    const double t = k * dt;
    const double w = w_inf * (1.0 - std::exp(-t / tau));
    const double theta = w_inf * (t - tau * (1.0 - std::exp(-t / tau)));
    ASSERT_NEAR(axis.state().motor_speed_rad_s, w, 1e-9 * w_inf) << "t=" << t;
    ASSERT_NEAR(axis.state().output_angle_rad, theta / p.gearbox.ratio, 1e-11) << "t=" << t;
    ASSERT_NEAR(axis.state().current_a, (v - p.motor.back_emf_v_s_per_rad * w) / 2.0, 1e-9);
  }
}

TEST(Axis, SecondOrderStepWithInductanceMatchesAnalyticSolution) {
  AxisParams p = simple_axis();
  p.motor.inductance_h = 0.5e-3;
  const double dt = 10e-6;
  Axis axis(p, dt, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(1.0);
  const auto [j, b] = reflect(p);
  const double kt = p.motor.torque_constant_nm_per_a, ke = p.motor.back_emf_v_s_per_rad;
  const double r = p.motor.resistance_ohm, l = p.motor.inductance_h;
  // Characteristic polynomial J L s² + (J R + b L) s + (b R + Kt Ke) = 0 (real roots here).
  const double qa = j * l, qb = j * r + b * l, qc = b * r + kt * ke;
  const double disc = qb * qb - 4.0 * qa * qc;
  ASSERT_GT(disc, 0.0);
  const double s1 = (-qb + std::sqrt(disc)) / (2.0 * qa);
  const double s2 = (-qb - std::sqrt(disc)) / (2.0 * qa);
  const double w_inf = kt * kSupply / qc;
  for (int k = 1; k <= 3000; ++k) {
    axis.substep();
    const double t = k * dt;
    const double e1 = std::exp(s1 * t), e2 = std::exp(s2 * t);
    const double w = w_inf * (1.0 + (s2 * e1 - s1 * e2) / (s1 - s2));
    const double dw = w_inf * s1 * s2 * (e1 - e2) / (s1 - s2);
    const double i = (j * dw + b * w) / kt;
    ASSERT_NEAR(axis.state().motor_speed_rad_s, w, 1e-8 * w_inf) << "t=" << t;
    ASSERT_NEAR(axis.state().current_a, i, 1e-8 * kSupply / r) << "t=" << t;
  }
}

TEST(Axis, ResultDoesNotDependOnSubstepsWithoutNonlinearities) {
  const AxisParams p = simple_axis();
  Axis coarse(p, 100e-6, 1), fine(p, 10e-6, 1);
  for (Axis* a : {&coarse, &fine}) {
    a->set_bridge_enabled(true);
  }
  for (int tick = 0; tick < 300; ++tick) {
    const double duty = std::sin(tick * 0.05);
    coarse.set_duty(duty);
    fine.set_duty(duty);
    coarse.advance(1);
    fine.advance(10);
    ASSERT_NEAR(coarse.state().output_angle_rad, fine.state().output_angle_rad, 1e-12);
    ASSERT_NEAR(coarse.state().motor_speed_rad_s, fine.state().motor_speed_rad_s, 1e-9);
  }
}

TEST(Axis, EfficiencyScalesTheReflectedLoad) {
  AxisParams p = simple_axis();
  p.gearbox.efficiency = 0.5;
  p.load.viscous_nm_s_per_rad = 1e-2;
  Axis axis(p, 50e-6, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.25);
  for (int k = 0; k < 20000; ++k)
    axis.substep();  // 1 s, many time constants
  const double kt = p.motor.torque_constant_nm_per_a;
  const double b_e = p.load.viscous_nm_s_per_rad / (0.5 * 100.0) + kt * kt / 2.0;
  const double w_inf = kt * 0.25 * kSupply / (2.0 * b_e);
  EXPECT_NEAR(axis.state().motor_speed_rad_s, w_inf, 1e-9 * w_inf);
  EXPECT_NEAR(axis.state().output_speed_rad_s, w_inf / 10.0, 1e-9 * w_inf);
}

TEST(Axis, CoulombFrictionDeceleratesLinearlyAndStops) {
  AxisParams p = simple_axis();
  p.load.viscous_nm_s_per_rad = 0.0;
  p.load.coulomb_nm = 0.002;  // 2e-4 N·m at the motor
  const double dt = 20e-6;
  Axis axis(p, dt, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.5);
  for (int k = 0; k < 2000; ++k)
    axis.substep();
  axis.set_bridge_enabled(false);  // coast: only friction acts now
  const double w0 = axis.state().motor_speed_rad_s;
  ASSERT_GT(w0, 100.0);
  const auto [j, b] = reflect(p);
  const double decel = 0.002 / 10.0 / j;
  const double stop_t = w0 / decel;
  const int steps = static_cast<int>(stop_t / dt) + 50;
  for (int k = 1; k <= steps; ++k) {
    axis.substep();
    const double t = k * dt;
    const double expected = std::max(0.0, w0 - decel * t);
    ASSERT_NEAR(axis.state().motor_speed_rad_s, expected,
                1e-9 * w0 + (t > stop_t - dt ? decel * dt : 0.0));
    ASSERT_EQ(axis.state().current_a, 0.0);
  }
  const double rest = axis.state().output_angle_rad;
  for (int k = 0; k < 1000; ++k)
    axis.substep();
  EXPECT_EQ(axis.state().motor_speed_rad_s, 0.0);
  EXPECT_EQ(axis.state().output_angle_rad, rest);
}

TEST(Axis, StictionHoldsBelowBreakawayAndReleasesAbove) {
  AxisParams p = simple_axis();
  p.load.coulomb_nm = 0.004;
  p.load.static_nm = 0.005;  // 5e-4 N·m at the motor = Kt V / R at V = 0.04 V
  {
    Axis axis(p, 25e-6, 1);
    axis.set_bridge_enabled(true);
    axis.set_duty(0.035 / kSupply);
    for (int k = 0; k < 4000; ++k)
      axis.substep();
    EXPECT_EQ(axis.state().output_angle_rad, 0.0);
    EXPECT_NEAR(axis.state().current_a, 0.035 / 2.0, 1e-12);  // stalled: i = V/R
  }
  {
    Axis axis(p, 25e-6, 1);
    axis.set_bridge_enabled(true);
    axis.set_duty(0.045 / kSupply);
    for (int k = 0; k < 4000; ++k)
      axis.substep();
    EXPECT_GT(axis.state().output_angle_rad, 1e-4);
  }
}

TEST(Axis, BacklashLetsTheMotorCrossTheGapOnReversal) {
  AxisParams p = simple_axis();
  p.gearbox.backlash_rad = 0.01;
  p.load.coulomb_nm = 0.001;
  Axis axis(p, 25e-6, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.3);
  for (int k = 0; k < 2000; ++k)
    axis.substep();
  auto gap = [&] {
    return axis.state().motor_angle_rad / p.gearbox.ratio - axis.state().output_angle_rad;
  };
  EXPECT_EQ(axis.state().mesh_side, 1);
  EXPECT_NEAR(gap(), 0.005, 1e-12);
  const double motor_speed = axis.state().motor_speed_rad_s;
  // Reverse. The teeth part at once (the motor brakes harder than the load's friction), the
  // motor crosses the gap, and the teeth meet on the other side.
  axis.set_duty(-0.3);
  bool opened = false;
  for (int k = 0; k < 8000; ++k) {
    axis.substep();
    opened = opened || axis.state().mesh_side == 0;
  }
  EXPECT_TRUE(opened);
  EXPECT_EQ(axis.state().mesh_side, -1);
  EXPECT_NEAR(gap(), -0.005, 1e-12);
  EXPECT_NEAR(axis.state().motor_speed_rad_s, -motor_speed, 0.05 * motor_speed);
}

TEST(Axis, HardStopHoldsTheOutputAndTheMotorStalls) {
  AxisParams p = simple_axis();
  p.hard_stop = {true, -0.2, 0.2};
  Axis axis(p, 25e-6, 1);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.2);
  for (int k = 0; k < 40000; ++k)
    axis.substep();
  EXPECT_DOUBLE_EQ(axis.state().output_angle_rad, 0.2);
  EXPECT_EQ(axis.state().output_speed_rad_s, 0.0);
  EXPECT_NEAR(axis.state().current_a, 0.2 * kSupply / 2.0, 1e-9);
  axis.set_duty(-0.2);  // and it leaves the stop again
  for (int k = 0; k < 400; ++k)
    axis.substep();
  EXPECT_LT(axis.state().output_angle_rad, 0.2);
}

TEST(Axis, JammedLoadDoesNotMoveAndDrawsStallCurrent) {
  AxisParams p = simple_axis();
  p.motor.inductance_h = 0.3e-3;
  Axis axis(p, 25e-6, 1);
  axis.set_jammed(true);
  axis.set_bridge_enabled(true);
  axis.set_duty(0.1);
  for (int k = 0; k < 4000; ++k)
    axis.substep();
  EXPECT_EQ(axis.state().output_angle_rad, 0.0);
  EXPECT_NEAR(axis.state().current_a, 0.1 * kSupply / 2.0, 1e-9);
  axis.set_jammed(false);
  for (int k = 0; k < 400; ++k)
    axis.substep();
  EXPECT_GT(axis.state().output_angle_rad, 0.0);
}

TEST(Axis, DisabledBridgeCarriesNoCurrentAndDoesNotDrive) {
  const AxisParams p = simple_axis();
  Axis axis(p, 25e-6, 1);
  axis.set_duty(1.0);  // duty without enable does nothing
  for (int k = 0; k < 400; ++k)
    axis.substep();
  EXPECT_EQ(axis.state().output_angle_rad, 0.0);
  EXPECT_EQ(axis.state().current_a, 0.0);
  EXPECT_EQ(axis.terminal_voltage_v(), 0.0);
}

TEST(Axis, DutyIsClampedToTheBridgeLimitAndNonFiniteIsZero) {
  AxisParams p = simple_axis();
  p.bridge.max_duty = 0.9;
  Axis axis(p, 25e-6, 1);
  axis.set_duty(3.0);
  EXPECT_EQ(axis.duty(), 0.9);
  axis.set_duty(-3.0);
  EXPECT_EQ(axis.duty(), -0.9);
  axis.set_duty(std::nan(""));
  EXPECT_EQ(axis.duty(), 0.0);
}

TEST(Axis, CurrentSenseQuantisesAndSaturates) {
  AxisParams p = simple_axis();
  p.current_sense.lsb_a = 0.01;
  p.current_sense.range_a = 2.0;
  Axis axis(p, 25e-6, 1);
  axis.set_jammed(true);
  axis.set_bridge_enabled(true);
  axis.set_duty(1.0 / kSupply);  // 1 V → 0.5 A stalled
  axis.advance(4);
  EXPECT_NEAR(axis.measured_current_a(), 0.5, 1e-12);
  axis.set_duty(0.5);  // 6 A stalled, beyond the range
  axis.advance(4);
  EXPECT_EQ(axis.measured_current_a(), 2.0);
}

TEST(Axis, EncoderFollowsTheMotorShaftThroughTheGearbox) {
  AxisParams p = simple_axis();
  p.initial_position_rad = 0.4;
  Axis axis(p, 25e-6, 1);
  EXPECT_EQ(axis.encoder_count(), 0);  // counts from power-on
  axis.set_bridge_enabled(true);
  axis.set_duty(0.2);
  for (int k = 0; k < 100; ++k)
    axis.advance(4);
  const double moved_motor_rad = (axis.state().output_angle_rad - 0.4) * p.gearbox.ratio;
  const double counts = moved_motor_rad * 2000.0 / (2.0 * std::acos(-1.0));
  EXPECT_LE(std::abs(static_cast<double>(axis.encoder_count()) - counts), 1.0);
}

TEST(Axis, RejectsImpossibleParameters) {
  AxisParams p = simple_axis();
  p.gearbox.ratio = 0.0;
  EXPECT_THROW(Axis(p, 25e-6, 1), std::invalid_argument);
  p = simple_axis();
  EXPECT_THROW(Axis(p, 0.0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace vergence::plant
