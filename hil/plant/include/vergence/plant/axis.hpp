// One servo axis of the robot as the firmware sees it: H-bridge → brushed DC motor → gearbox
// (with backlash) → load with Coulomb and viscous friction and end stops, and its sensors
// (current sense, quadrature encoder with index, limit switches).
//
// Integration. Between two events the axis is linear in (angle, speed, current) with the
// terminal voltage and the friction torque held constant, so each substep is advanced with the
// exact discretisation of linear.hpp. The nonlinear parts are handled at substep boundaries:
//   * Coulomb friction (with a breakaway level ≥ the kinetic level) enters as a constant torque
//     opposing the motion; a substep in which the speed would reverse ends in "stick" (speed 0),
//     and a stuck body breaks away only when its driving torque exceeds the breakaway level.
//   * Backlash: in mesh, motor and load move as one body (load reflected through the ratio and
//     the efficiency); when the load would have to pull on the gear the mesh opens and the two
//     move separately until the gap closes again in an inelastic impact (momentum conserved).
//   * End stops and a jammed load are inelastic: the output is held, the motor stalls.
// The PWM duty is latched once per servo tick, so with no friction and a rigid mesh the result
// equals the analytic solution to rounding, however many substeps there are.
//
// Efficiency is modelled as a loss proportional to the load: the motor sees the load's inertia,
// viscous and Coulomb friction multiplied by 1/η (the same in both directions of power flow).
#pragma once

#include <cstdint>
#include <vector>

#include "vergence/plant/encoder.hpp"
#include "vergence/plant/limit_switch.hpp"
#include "vergence/plant/linear.hpp"
#include "vergence/plant/params.hpp"
#include "vergence/plant/random.hpp"

namespace vergence::plant {

// The true physical state of an axis (ground truth; the firmware only sees the sensors).
struct AxisState {
  double motor_angle_rad = 0.0;
  double motor_speed_rad_s = 0.0;
  double current_a = 0.0;
  double output_angle_rad = 0.0;
  double output_speed_rad_s = 0.0;
  int mesh_side = 1;  // +1 / −1: gear teeth in contact pushing +/−; 0: inside the backlash gap
};

class Axis {
 public:
  // `substep_s` is the integration step (the servo period / substeps); `seed` feeds the sensor
  // noise of this axis only.
  Axis(const AxisParams& params, double substep_s, std::uint64_t seed);

  // --- Actuator inputs (held until changed; the firmware writes them once per tick) ---
  // PWM duty in [−1, 1], clamped to ±max_duty. Positive drives the output angle positive.
  void set_duty(double duty);
  // Bridge enable. Disabled = all switches off: the winding is open, no current, the axis coasts.
  void set_bridge_enabled(bool enabled);

  // --- Time ---
  // Advance the mechanics and electrics by one integration step.
  void substep();
  // Bring the sensors up to date after `elapsed_s` of motion and latch what the firmware reads
  // this tick (draws the sensor noise). The encoder's index mark is detected from the change of
  // revolution, so it is never missed however far the shaft turned; limit switches follow the
  // angle at the sample (10 kHz, far finer than any switch's hysteresis).
  void sample_sensors(double elapsed_s);
  void advance(std::uint32_t substeps) {
    for (std::uint32_t k = 0; k < substeps; ++k)
      substep();
    sample_sensors(dt_s_ * static_cast<double>(substeps));
  }

  // --- Sensors, as the firmware reads them ---
  std::int64_t encoder_count() const { return encoder_.count(); }
  Encoder& encoder() { return encoder_; }
  const Encoder& encoder() const { return encoder_; }
  double measured_current_a() const { return measured_current_a_; }
  std::size_t limit_switch_count() const { return limits_.size(); }
  bool limit_active(std::size_t index) const { return limits_.at(index).active(); }
  LimitSwitch& limit_switch(std::size_t index) { return limits_.at(index); }

  // The controller was reset: bridge off, duty 0, encoder counter restarted at 0. The
  // mechanics keep their state (a moving axis coasts on).
  void controller_power_cycle();

  // --- Faults ---
  // A jammed load cannot move (a seized bearing, a cable caught); the motor stalls against it.
  void set_jammed(bool jammed) { jammed_ = jammed; }
  bool jammed() const { return jammed_; }

  // --- Ground truth ---
  const AxisState& state() const { return state_; }
  double terminal_voltage_v() const { return enabled_ ? duty_ * params_.bridge.supply_v : 0.0; }
  double duty() const { return duty_; }
  bool bridge_enabled() const { return enabled_; }
  const AxisParams& params() const { return params_; }
  double substep_s() const { return dt_s_; }

 private:
  // One rigid body as integrated by a DiscreteModel.
  struct Body {
    double angle_rad = 0.0;
    double speed_rad_s = 0.0;
    double current_a = 0.0;
    bool stuck = false;
  };
  struct Friction {
    double kinetic_nm = 0.0;
    double breakaway_nm = 0.0;
  };

  void step_body(const DiscreteModel& model, Body& body, const Friction& friction,
                 bool electrical) const;
  void step_locked_current(Body& body) const;
  double motor_drive_nm(const Body& body) const;
  bool pushing_into_stop() const;
  void step_in_mesh();
  void step_in_gap();
  void close_gap(int side);
  void apply_end_stops();
  void sync_state();

  AxisParams params_;
  double dt_s_;
  double ratio_;
  double half_gap_rad_;
  double resistance_ohm_;
  double load_reflect_;  // 1 / (η N²): load inertia and viscous friction seen at the motor
  DiscreteModel mesh_powered_, mesh_open_, motor_powered_, motor_open_, load_free_;
  Friction mesh_friction_{}, motor_friction_{}, load_friction_{};
  double locked_decay_ = 0.0;  // exp(−R dt / L) for the locked-rotor current

  Body motor_{};  // motor shaft, or the whole drive train when in mesh
  Body load_{};   // the load when the mesh is open (backlash gap)
  AxisState state_{};
  double duty_ = 0.0;
  bool enabled_ = false;
  bool jammed_ = false;

  Rng rng_;
  Encoder encoder_;
  std::vector<LimitSwitch> limits_;
  double measured_current_a_ = 0.0;
};

}  // namespace vergence::plant
