// Closed-loop specs of every axis: the firmware core servoing the plant of the default robot.
//
// Step (MoveAxis-like move_to of 0.3 rad on the head and the steering):
//   overshoot            ≤ 2 % of the step
//   settling             within ±2 mrad of the target no later than 60 ms after the planned end
//   steady-state error   ≤ 1 mrad 300 ms after the planned end (backlash/2 + a few counts)
// Saccade (all four head axes together): the commanded duration equals the host's prediction
// (fw::saccade_duration_s); the measured arrival — the time after the motion's start from
// which every axis stays within 2 % of its amplitude (at least 1 mrad) of its target — is within
// 5 % of the predicted duration of the planned arrival by the same definition; every axis ends
// within 2 mrad.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "hil_rig.hpp"
#include "vergence/fw/trajectory.hpp"

namespace vergence::emulator::test {
namespace {

using fw::AxisId;

struct StepCase {
  AxisId axis;
  double step_rad;
};

class StepResponse : public ::testing::TestWithParam<StepCase> {};

TEST_P(StepResponse, MeetsOvershootSettlingAndSteadyStateSpecs) {
  const StepCase c = GetParam();
  HilRig rig;
  rig.enable_all();
  double duration_s = 0.0;
  ASSERT_EQ(rig.ctl().move_to(c.axis, c.step_rad, 0.0, 0.0, &duration_s), fw::CommandResult::ok);
  const double latency_s = rig.config.plan_latency_ticks / rig.config.servo_hz;
  const double planned_end_s = latency_s + duration_s;
  double t_s = 0.0, peak = 0.0, last_outside_s = 0.0;
  rig.run(planned_end_s + 0.3, [&] {
    t_s += 1.0 / rig.config.servo_hz;
    const double a = rig.angle(c.axis);
    peak = std::max(peak, c.step_rad > 0 ? a : -a);
    if (std::abs(a - c.step_rad) > 0.002) last_outside_s = t_s;
  });
  const double overshoot = peak - std::abs(c.step_rad);
  EXPECT_LE(overshoot, 0.02 * std::abs(c.step_rad));
  EXPECT_LE(last_outside_s, planned_end_s + 0.060) << "planned end " << planned_end_s;
  EXPECT_LE(std::abs(rig.angle(c.axis) - c.step_rad), 0.001);
  EXPECT_EQ(rig.status(c.axis).state, fw::DriveState::operating);
  EXPECT_EQ(rig.ctl().status().faults, 0U);
}

INSTANTIATE_TEST_SUITE_P(EveryPositionAxis, StepResponse,
                         ::testing::Values(StepCase{AxisId::pan, 0.3}, StepCase{AxisId::pan, -0.5},
                                           StepCase{AxisId::elevation, 0.3},
                                           StepCase{AxisId::vergence_left, 0.3},
                                           StepCase{AxisId::vergence_right, 0.3},
                                           StepCase{AxisId::steering, 0.3}),
                         [](const auto& param_info) {
                           return std::string(kAxisNames[fw::axis_index(param_info.param.axis)]) +
                                  (param_info.param.step_rad < 0 ? "_negative" : "");
                         });

class Saccade : public ::testing::TestWithParam<double> {};

TEST_P(Saccade, MeasuredDurationMatchesThePlannersPrediction) {
  const double amp = GetParam();
  HilRig rig;
  rig.enable_all();
  const std::array<fw::SaccadeTarget, 4> targets = {{{AxisId::pan, amp},
                                                     {AxisId::elevation, -0.6 * amp},
                                                     {AxisId::vergence_left, 0.5 * amp},
                                                     {AxisId::vergence_right, 0.4 * amp}}};
  // The prediction the host makes (pure function of the planner).
  std::vector<double> start(4, 0.0), goal(4);
  std::vector<fw::MotionLimits> limits(4);
  for (std::size_t i = 0; i < 4; ++i) {
    goal[i] = targets[i].target_rad;
    const auto& ac = rig.config.axes[fw::axis_index(targets[i].axis)];
    limits[i] = {ac.max_velocity_rad_s, ac.max_accel_rad_s2};
  }
  const auto predicted = fw::saccade_duration_s(start, goal, limits, rig.config.servo_hz);
  ASSERT_TRUE(predicted.ok());
  double commanded_s = 0.0;
  ASSERT_EQ(rig.ctl().saccade(targets, &commanded_s), fw::CommandResult::ok);
  EXPECT_NEAR(commanded_s, *predicted.value, 0.5 / rig.config.servo_hz);

  // Arrival: every axis within its band (2 % of its amplitude, at least 1 mrad) for good. The
  // same definition is applied to the planned profiles and to the true motion, so the
  // comparison is of like with like.
  std::vector<fw::AxisMove> moves(4);
  std::array<double, 4> band{};
  for (std::size_t i = 0; i < 4; ++i) {
    moves[i] = {{0.0, 0.0}, goal[i], limits[i]};
    band[i] = std::max(0.001, 0.02 * std::abs(goal[i]));
  }
  std::vector<fw::TickProfile> profiles(4);
  ASSERT_TRUE(fw::plan_synchronized(moves, rig.config.servo_hz, profiles).ok());
  std::uint32_t planned_ticks = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    std::uint32_t k = 0;
    while (std::abs(profiles[i].state_at_tick(k).position - goal[i]) > band[i])
      ++k;
    planned_ticks = std::max(planned_ticks, k);
  }
  const double planned_arrival_s = planned_ticks / rig.config.servo_hz;
  const double latency_s = rig.config.plan_latency_ticks / rig.config.servo_hz;
  double t_s = 0.0, last_outside_s = 0.0;
  rig.run(*predicted.value + 0.3, [&] {
    t_s += 1.0 / rig.config.servo_hz;
    for (std::size_t i = 0; i < 4; ++i) {
      if (std::abs(rig.angle(targets[i].axis) - goal[i]) > band[i]) last_outside_s = t_s;
    }
  });
  const double measured_arrival_s = last_outside_s - latency_s;
  EXPECT_NEAR(measured_arrival_s, planned_arrival_s, 0.05 * *predicted.value)
      << "predicted duration " << *predicted.value;
  for (const auto& t : targets) {
    EXPECT_NEAR(rig.angle(t.axis), t.target_rad, 0.002) << kAxisNames[fw::axis_index(t.axis)];
  }
  EXPECT_EQ(rig.ctl().status().faults, 0U);
}

INSTANTIATE_TEST_SUITE_P(Amplitudes, Saccade, ::testing::Values(0.05, 0.2, 0.5, 1.0));

}  // namespace
}  // namespace vergence::emulator::test
