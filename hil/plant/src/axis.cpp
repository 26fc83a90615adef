#include "vergence/plant/axis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vergence::plant {

namespace {

double sign(double v) {
  return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

// The continuous model of one rigid body driven by the motor (x = angle, speed, current;
// u = terminal voltage, external torque). `electrical` false: the winding is open (bridge off)
// or absent (the free load), so the body feels only the external torque and its viscous friction.
ContinuousModel body_model(double inertia, double viscous, const DcMotorParams& motor,
                           double resistance_ohm, bool electrical) {
  ContinuousModel m;
  m.a[0][1] = 1.0;
  m.b[1][1] = 1.0 / inertia;
  if (!electrical) {
    m.a[1][1] = -viscous / inertia;
    return m;
  }
  const double kt = motor.torque_constant_nm_per_a;
  const double ke = motor.back_emf_v_s_per_rad;
  if (motor.inductance_h > 0.0) {
    // J ω' = Kt i − b ω + τ;  L i' = u − R i − Ke ω
    m.a[1][1] = -viscous / inertia;
    m.a[1][2] = kt / inertia;
    m.a[2][1] = -ke / motor.inductance_h;
    m.a[2][2] = -resistance_ohm / motor.inductance_h;
    m.b[2][0] = 1.0 / motor.inductance_h;
  } else {
    // i = (u − Ke ω)/R substituted: J ω' = (Kt/R) u − (b + Kt Ke / R) ω + τ
    m.a[1][1] = -(viscous + kt * ke / resistance_ohm) / inertia;
    m.b[1][0] = kt / (resistance_ohm * inertia);
  }
  return m;
}

void require(bool ok, const std::string& axis, const char* what) {
  if (!ok) throw std::invalid_argument("plant axis '" + axis + "': " + what);
}

}  // namespace

Axis::Axis(const AxisParams& params, double substep_s, std::uint64_t seed)
    : params_(params),
      dt_s_(substep_s),
      ratio_(params.gearbox.ratio),
      half_gap_rad_(0.5 * params.gearbox.backlash_rad),
      resistance_ohm_(params.motor.resistance_ohm + params.bridge.on_resistance_ohm),
      load_reflect_(1.0 /
                    (params.gearbox.efficiency * params.gearbox.ratio * params.gearbox.ratio)),
      rng_(Rng::derive_seed(seed, 0)) {
  const auto& m = params_.motor;
  const auto& g = params_.gearbox;
  const auto& l = params_.load;
  require(substep_s > 0.0 && std::isfinite(substep_s), params.name, "substep must be > 0");
  require(m.resistance_ohm > 0.0, params.name, "motor resistance must be > 0");
  require(m.inductance_h >= 0.0, params.name, "motor inductance must be >= 0");
  require(m.rotor_inertia_kg_m2 > 0.0, params.name, "rotor inertia must be > 0");
  require(g.ratio > 0.0, params.name, "gear ratio must be > 0");
  require(g.efficiency > 0.0 && g.efficiency <= 1.0, params.name, "efficiency must be in (0, 1]");
  require(g.backlash_rad >= 0.0, params.name, "backlash must be >= 0");
  require(l.inertia_kg_m2 > 0.0, params.name, "load inertia must be > 0");
  require(params.encoder.counts_per_rev > 0, params.name, "counts_per_rev must be > 0");
  require(params.current_sense.lsb_a > 0.0, params.name, "current LSB must be > 0");

  const double mesh_inertia = m.rotor_inertia_kg_m2 + l.inertia_kg_m2 * load_reflect_;
  const double mesh_viscous = m.viscous_nm_s_per_rad + l.viscous_nm_s_per_rad * load_reflect_;
  mesh_powered_ =
      DiscreteModel(body_model(mesh_inertia, mesh_viscous, m, resistance_ohm_, true), dt_s_);
  mesh_open_ =
      DiscreteModel(body_model(mesh_inertia, mesh_viscous, m, resistance_ohm_, false), dt_s_);
  motor_powered_ = DiscreteModel(
      body_model(m.rotor_inertia_kg_m2, m.viscous_nm_s_per_rad, m, resistance_ohm_, true), dt_s_);
  motor_open_ = DiscreteModel(
      body_model(m.rotor_inertia_kg_m2, m.viscous_nm_s_per_rad, m, resistance_ohm_, false), dt_s_);
  load_free_ = DiscreteModel(
      body_model(l.inertia_kg_m2, l.viscous_nm_s_per_rad, m, resistance_ohm_, false), dt_s_);

  const double load_breakaway =
      l.static_nm < 0.0 ? l.coulomb_nm : std::max(l.static_nm, l.coulomb_nm);
  const double torque_reflect = 1.0 / (g.efficiency * g.ratio);
  mesh_friction_ = {m.coulomb_nm + l.coulomb_nm * torque_reflect,
                    m.coulomb_nm + load_breakaway * torque_reflect};
  motor_friction_ = {m.coulomb_nm, m.coulomb_nm};
  load_friction_ = {l.coulomb_nm, load_breakaway};
  locked_decay_ = m.inductance_h > 0.0 ? std::exp(-resistance_ohm_ * dt_s_ / m.inductance_h) : 0.0;

  // Power-on: at rest at the initial output angle, teeth in contact on the + side.
  state_.mesh_side = 1;
  motor_.angle_rad = ratio_ * (params_.initial_position_rad + half_gap_rad_);
  load_.angle_rad = params_.initial_position_rad;
  sync_state();

  const double shaft =
      params_.encoder.mount == EncoderMount::motor ? motor_.angle_rad : load_.angle_rad;
  encoder_ = Encoder(params_.encoder, shaft, Rng::derive_seed(seed, 1));
  for (const auto& ls : params_.limit_switches) {
    limits_.emplace_back(ls, params_.initial_position_rad);
  }
  sample_sensors(0.0);
}

void Axis::set_duty(double duty) {
  if (!std::isfinite(duty)) duty = 0.0;
  const double limit = params_.bridge.max_duty;
  duty_ = std::clamp(duty, -limit, limit);
}

void Axis::set_bridge_enabled(bool enabled) {
  enabled_ = enabled;
  if (!enabled) {
    // The freewheel diodes return the winding's energy to the bus within microseconds; the
    // model drops the current at once.
    motor_.current_a = 0.0;
    state_.current_a = 0.0;
  }
}

void Axis::controller_power_cycle() {
  set_duty(0.0);
  set_bridge_enabled(false);
  encoder_.power_cycle(params_.encoder.mount == EncoderMount::motor ? state_.motor_angle_rad
                                                                    : state_.output_angle_rad);
}

void Axis::step_locked_current(Body& body) const {
  if (!enabled_) {
    body.current_a = 0.0;
    return;
  }
  const double v = terminal_voltage_v();
  if (params_.motor.inductance_h > 0.0) {
    body.current_a = locked_decay_ * body.current_a + (1.0 - locked_decay_) * v / resistance_ohm_;
  } else {
    body.current_a = v / resistance_ohm_;
  }
}

void Axis::step_body(const DiscreteModel& model, Body& body, const Friction& friction,
                     bool electrical) const {
  const double v = electrical ? terminal_voltage_v() : 0.0;
  const bool has_friction = friction.kinetic_nm > 0.0 || friction.breakaway_nm > 0.0;
  double friction_nm = 0.0;
  if (has_friction) {
    if (body.stuck || body.speed_rad_s == 0.0) {
      const double drive_nm = electrical ? motor_drive_nm(body) : 0.0;
      if (std::abs(drive_nm) <= friction.breakaway_nm) {
        body.speed_rad_s = 0.0;
        body.stuck = true;
        if (electrical) {
          step_locked_current(body);
        } else {
          body.current_a = 0.0;
        }
        return;
      }
      body.stuck = false;
      friction_nm = -sign(drive_nm) * friction.kinetic_nm;
    } else {
      friction_nm = -sign(body.speed_rad_s) * friction.kinetic_nm;
    }
  }
  const StateVector x =
      model.step({body.angle_rad, body.speed_rad_s, body.current_a}, {v, friction_nm});
  body.angle_rad = x[0];
  body.speed_rad_s = x[1];
  if (friction_nm != 0.0 && x[1] * friction_nm > 0.0) {
    // Friction can bring the body to rest within the step but never push it backwards.
    body.speed_rad_s = 0.0;
    body.stuck = true;
  }
  if (!electrical) {
    body.current_a = 0.0;
  } else if (params_.motor.inductance_h > 0.0) {
    body.current_a = x[2];
  } else {
    body.current_a = (v - params_.motor.back_emf_v_s_per_rad * body.speed_rad_s) / resistance_ohm_;
  }
}

double Axis::motor_drive_nm(const Body& body) const {
  if (!enabled_) return 0.0;
  const double i =
      params_.motor.inductance_h > 0.0 ? body.current_a : terminal_voltage_v() / resistance_ohm_;
  return params_.motor.torque_constant_nm_per_a * i;
}

bool Axis::pushing_into_stop() const {
  const auto& stop = params_.hard_stop;
  if (!stop.enabled || motor_.speed_rad_s != 0.0) return false;
  const double out = state_.output_angle_rad;
  const double drive = motor_drive_nm(motor_);
  return (out >= stop.max_rad && drive >= 0.0) || (out <= stop.min_rad && drive <= 0.0);
}

void Axis::step_in_mesh() {
  const double side = static_cast<double>(state_.mesh_side);
  if (jammed_ || pushing_into_stop()) {
    // Blocked: the output cannot move, the rotor stalls, only the current evolves.
    motor_.speed_rad_s = 0.0;
    motor_.stuck = true;
    step_locked_current(motor_);
  } else {
    const double output_speed_before = motor_.speed_rad_s / ratio_;
    step_body(enabled_ ? mesh_powered_ : mesh_open_, motor_, mesh_friction_, enabled_);
    if (half_gap_rad_ > 0.0) {
      // The torque the gear must put into the load to move it as it just moved. If it would have
      // to pull, the teeth part and the load goes its own way inside the gap.
      const double output_speed = motor_.speed_rad_s / ratio_;
      const double accel = (output_speed - output_speed_before) / dt_s_;
      const auto& l = params_.load;
      const double contact_nm = l.inertia_kg_m2 * accel + l.viscous_nm_s_per_rad * output_speed +
                                sign(output_speed) * l.coulomb_nm;
      if (side * contact_nm < 0.0) {
        load_.angle_rad = motor_.angle_rad / ratio_ - side * half_gap_rad_;
        load_.speed_rad_s = output_speed;
        load_.current_a = 0.0;
        load_.stuck = output_speed == 0.0;
        motor_.stuck = motor_.speed_rad_s == 0.0;
        state_.mesh_side = 0;
        return;
      }
    }
  }
}

void Axis::close_gap(int side) {
  const double j_rotor = params_.motor.rotor_inertia_kg_m2;
  const double j_load = params_.load.inertia_kg_m2 * load_reflect_;
  if (jammed_) {
    motor_.angle_rad = ratio_ * (load_.angle_rad + static_cast<double>(side) * half_gap_rad_);
    motor_.speed_rad_s = 0.0;
    motor_.stuck = true;
  } else {
    // Inelastic impact of the teeth: momentum (at the motor shaft) is conserved.
    motor_.speed_rad_s =
        (j_rotor * motor_.speed_rad_s + j_load * ratio_ * load_.speed_rad_s) / (j_rotor + j_load);
    motor_.stuck = false;
  }
  state_.mesh_side = side;
}

void Axis::step_in_gap() {
  step_body(enabled_ ? motor_powered_ : motor_open_, motor_, motor_friction_, enabled_);
  if (jammed_) {
    load_.speed_rad_s = 0.0;
    load_.stuck = true;
  } else {
    step_body(load_free_, load_, load_friction_, false);
  }
  const double gap = motor_.angle_rad / ratio_ - load_.angle_rad;
  if (gap >= half_gap_rad_) {
    close_gap(1);
  } else if (gap <= -half_gap_rad_) {
    close_gap(-1);
  }
}

void Axis::apply_end_stops() {
  const auto& stop = params_.hard_stop;
  if (!stop.enabled) return;
  const double out = state_.output_angle_rad;
  if (out >= stop.min_rad && out <= stop.max_rad) return;
  const double held = std::clamp(out, stop.min_rad, stop.max_rad);
  if (state_.mesh_side != 0) {
    motor_.angle_rad = ratio_ * (held + static_cast<double>(state_.mesh_side) * half_gap_rad_);
    motor_.speed_rad_s = 0.0;
  } else {
    load_.angle_rad = held;
    load_.speed_rad_s = 0.0;
    const double gap = motor_.angle_rad / ratio_ - load_.angle_rad;
    if (std::abs(gap) >= half_gap_rad_) close_gap(gap > 0.0 ? 1 : -1);
  }
}

void Axis::sync_state() {
  if (state_.mesh_side != 0) {
    state_.output_angle_rad =
        motor_.angle_rad / ratio_ - static_cast<double>(state_.mesh_side) * half_gap_rad_;
    state_.output_speed_rad_s = motor_.speed_rad_s / ratio_;
  } else {
    state_.output_angle_rad = load_.angle_rad;
    state_.output_speed_rad_s = load_.speed_rad_s;
  }
  state_.motor_angle_rad = motor_.angle_rad;
  state_.motor_speed_rad_s = motor_.speed_rad_s;
  state_.current_a = motor_.current_a;
}

void Axis::substep() {
  if (state_.mesh_side != 0) {
    step_in_mesh();
  } else {
    step_in_gap();
  }
  sync_state();
  if (params_.hard_stop.enabled) {
    apply_end_stops();
    sync_state();
  }
}

void Axis::sample_sensors(double elapsed_s) {
  const double shaft = params_.encoder.mount == EncoderMount::motor ? state_.motor_angle_rad
                                                                    : state_.output_angle_rad;
  if (elapsed_s > 0.0) encoder_.update(shaft, elapsed_s);
  for (auto& ls : limits_)
    ls.update(state_.output_angle_rad);
  encoder_.sample(shaft);
  const auto& cs = params_.current_sense;
  double sensed = state_.current_a + cs.offset_a;
  if (cs.noise_a > 0.0) sensed += cs.noise_a * rng_.normal();
  sensed = std::round(sensed / cs.lsb_a) * cs.lsb_a;
  measured_current_a_ = std::clamp(sensed, -cs.range_a, cs.range_a);
}

}  // namespace vergence::plant
