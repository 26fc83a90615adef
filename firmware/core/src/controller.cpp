#include "vergence/fw/controller.hpp"

#include "vergence/fw/tick_sync.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::fw {
namespace {
constexpr double kQ16 = 65536.0;
constexpr double kQ32 = 4294967296.0;
// Both limit switches of every axis (TickConditions::limit_switches).
constexpr std::uint32_t kLimitSwitchBits = [] {
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < kAxisCount; ++i)
    m |= gpio_in::limit_negative(i) | gpio_in::limit_positive(i);
  return m;
}();

bool finite(double x) {
  return std::isfinite(x);
}
}  // namespace

const char* to_string(CommandResult r) {
  switch (r) {
    case CommandResult::ok:
      return "ok";
    case CommandResult::invalid_axis:
      return "no such axis";
    case CommandResult::not_fitted:
      return "axis not fitted (parameter axis.fitted = 0)";
    case CommandResult::not_operating:
      return "axis not operating: enable it first";
    case CommandResult::not_homed:
      return "axis not homed: home it first";
    case CommandResult::faulted:
      return "axis has a latched fault: clear faults first";
    case CommandResult::out_of_limits:
      return "target outside the soft limits or velocity above the maximum";
    case CommandResult::wrong_axis_kind:
      return "command does not suit this axis kind (position vs velocity)";
    case CommandResult::busy:
      return "previous request still pending: retry";
    case CommandResult::invalid_argument:
      return "argument not finite or malformed";
    case CommandResult::invalid_state:
      return "request does not apply in the axis' current state";
  }
  return "unknown";
}

void Controller::start(const ControllerConfig& config, std::uint32_t initial_faults) {
  config_ = config;
  heartbeat_timeout_us_ = static_cast<std::uint32_t>(std::lround(config.heartbeat_timeout_s * 1e6));
  hal_.servo.read_servo_inputs(in_);
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    counts_per_rad_[i] = config.axes[i].counts_per_rad();
    axes_[i].reset(derive_tuning(config.axes[i], config.servo_hz), in_.encoder_counts[i], false,
                   config.axes[i].fitted ? initial_faults : 0, i);
    main_[i] = MainAxis{};
  }
  odometry_.configure(config.odometry, config.axes[axis_index(AxisId::drive)],
                      config.axes[axis_index(AxisId::steering)]);
  odometry_.reset();
  odometry_queue_.reset();
  last_edges_ = in_.camera_trigger_edges;
  last_frame_taken_ = in_.camera_trigger_edges;
  now_us_ = in_.now_us;
  last_heartbeat_us_.store(static_cast<std::uint32_t>(in_.now_us), std::memory_order_release);
  tick_.store(0, std::memory_order_release);
}

void Controller::reconfigure(const ControllerConfig& config) {
  config_ = config;
  heartbeat_timeout_us_ = static_cast<std::uint32_t>(std::lround(config.heartbeat_timeout_s * 1e6));
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    counts_per_rad_[i] = config.axes[i].counts_per_rad();
    axes_[i].set_tuning(derive_tuning(config.axes[i], config.servo_hz));
  }
  // The ticks queued so far were measured with the old scales: integrate them with those.
  drain_odometry(odometry_queue_.published());
  const std::int64_t steering = odometry_.last_steering_counts();
  odometry_.configure(config.odometry, config.axes[axis_index(AxisId::drive)],
                      config.axes[axis_index(AxisId::steering)]);
  // configure() computes the curvature for steering 0; the tick queues the steering only when
  // it changes, so recompute it for where the steering is now.
  odometry_.step(0, steering);
}

void Controller::tick() {
  const std::uint32_t t = tick_.load(std::memory_order_relaxed);
  tick_sync::store_release(seq_, 2 * t + 1);  // odd: being written (inputs included)
  std::atomic_signal_fence(std::memory_order_seq_cst);
  hal_.servo.read_servo_inputs(in_);

  TickConditions c;
  c.tick = t;
  c.heartbeat_expired =
      static_cast<std::uint32_t>(in_.now_us) - tick_sync::load_acquire(last_heartbeat_us_) >
      heartbeat_timeout_us_;
  c.emergency_stop = (in_.gpio_in & gpio_in::emergency_stop) != 0;
  c.limit_switches = in_.gpio_in & kLimitSwitchBits;

  if (c.heartbeat_expired || c.emergency_stop) [[unlikely]] {
    for (Axis& a : axes_)
      a.raise_alarms(c);
  }
  const std::uint32_t gpio_in = in_.gpio_in;  // a local: the axes' byte stores may alias in_
  for (std::size_t i = 0; i < kAxisCount; ++i)
    out_.pwm_duty[i] = axes_[i].tick(in_.encoder_counts[i], gpio_in, i, c);
  // Each axis keeps its enable bit and its share of the LEDs with its state and faults
  // (Axis::output_bits), so the outputs are one OR per axis and no branch; after the loop,
  // which then keeps one register more.
  static_assert(kAxisCount == 6);
  out_.gpio_out = axes_[0].output_bits() | axes_[1].output_bits() | axes_[2].output_bits() |
                  axes_[3].output_bits() | axes_[4].output_bits() | axes_[5].output_bits();

  // Integrated by the main loop (OdometryQueue): the tick only queues the sample.
  odometry_queue_.push(axes_[axis_index(AxisId::drive)].delta_counts(),
                       axes_[axis_index(AxisId::steering)].position_counts());

  if (in_.camera_trigger_edges != last_edges_) {
    last_edges_ = in_.camera_trigger_edges;
    const std::uint32_t cs = capture_seq_.load(std::memory_order_relaxed);
    tick_sync::store_release(capture_seq_, cs + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    capture_.frame = in_.camera_trigger_edges;
    capture_.trigger_us = in_.camera_trigger_time_us;
    capture_.tick_us = in_.now_us;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      capture_.pos_q16[i] = axes_[i].position_estimate_q16();
      capture_.vel_q16[i] = axes_[i].velocity_estimate_q16();
    }
    std::atomic_signal_fence(std::memory_order_seq_cst);
    tick_sync::store_release(capture_seq_, cs + 2);
  }

  hal_.servo.write_servo_outputs(out_);
  now_us_ = in_.now_us;
  std::atomic_signal_fence(std::memory_order_seq_cst);
  tick_sync::store_release(tick_, t + 1);
  tick_sync::store_release(seq_, 2 * t + 2);
}

template <typename F>
void Controller::read_consistent(F&& f) const {
  // Sequence lock against the tick: on the MCU the tick may interrupt the copy; retry then.
  for (;;) {
    const std::uint32_t before = seq_.load(std::memory_order_acquire);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    f();
    std::atomic_signal_fence(std::memory_order_seq_cst);
    if ((before & 1u) == 0 && seq_.load(std::memory_order_acquire) == before) return;
  }
}

ControllerStatus Controller::status() const {
  ControllerStatus s;
  std::uint32_t odometry_queued = 0;
  read_consistent([&] {
    odometry_queued = odometry_queue_.published();
    s.tick = tick_.load(std::memory_order_relaxed);
    s.now_us = now_us_;
    s.faults = 0;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      const Axis& a = axes_[i];
      AxisStatus& st = s.axes[i];
      const double k = counts_per_rad_[i];
      st.state = a.state();
      st.faults = a.faults();
      st.homed = a.homed();
      st.position_rad = static_cast<double>(a.position_estimate_q16()) / kQ16 / k;
      st.velocity_rad_s =
          static_cast<double>(a.velocity_estimate_q16()) / kQ16 * config_.servo_hz / k;
      st.effort = static_cast<double>(a.duty_q15()) / kPwmDutyFullScale;
      st.reference_rad = static_cast<double>(a.reference().position_q32()) / kQ32 / k;
      st.reference_velocity_rad_s =
          static_cast<double>(a.reference().velocity_q32()) / kQ32 * config_.servo_hz / k;
      st.position_counts = a.position_counts();
      s.faults |= st.faults;
    }
    s.gpio_in = in_.gpio_in;
  });
  // The odometry up to the same tick as the rest of the snapshot (the main loop owns it).
  drain_odometry(odometry_queued);
  s.odometry = odometry_.state();
  s.odometry_overflows = odometry_queue_.overflows();
  s.pose = odometry_.to_pose(s.odometry);
  return s;
}

bool Controller::take_capture(CaptureEvent& out) {
  Capture c;
  for (;;) {
    const std::uint32_t before = capture_seq_.load(std::memory_order_acquire);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    c = capture_;
    std::atomic_signal_fence(std::memory_order_seq_cst);
    if ((before & 1u) == 0 && capture_seq_.load(std::memory_order_acquire) == before) break;
  }
  if (c.frame == last_frame_taken_) return false;
  out.frame_counter = c.frame;
  out.missed = c.frame - last_frame_taken_ - 1;
  out.trigger_time_us = c.trigger_us;
  // The latch happens at the first tick after the edge; move each position back to the edge
  // with the observer velocity.
  const double back_s =
      static_cast<double>(static_cast<std::int64_t>(c.tick_us - c.trigger_us)) * 1e-6;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const double k = counts_per_rad_[i];
    const double pos = static_cast<double>(c.pos_q16[i]) / kQ16 / k;
    const double vel = static_cast<double>(c.vel_q16[i]) / kQ16 * config_.servo_hz / k;
    out.position_rad[i] = pos - vel * back_s;
  }
  last_frame_taken_ = c.frame;
  return true;
}

void Controller::heartbeat() {
  last_heartbeat_us_.store(static_cast<std::uint32_t>(hal_.clock.now_us()),
                           std::memory_order_release);
}

CommandResult Controller::check_axis(AxisId axis) const {
  if (axis_index(axis) >= kAxisCount) return CommandResult::invalid_axis;
  if (!config_.axes[axis_index(axis)].fitted) return CommandResult::not_fitted;
  return CommandResult::ok;
}

CommandResult Controller::request(AxisId axis, AxisRequest r, std::uint32_t clear_mask) {
  if (const auto c = check_axis(axis); c != CommandResult::ok) return c;
  const std::size_t i = axis_index(axis);
  const ControllerStatus s = status();
  const AxisStatus& a = s.axes[i];
  switch (r) {
    case AxisRequest::none:
      return CommandResult::invalid_argument;
    case AxisRequest::enable:
      if (a.faults != 0) return CommandResult::faulted;
      if (!a.homed) return CommandResult::not_homed;
      if (a.state == DriveState::operating) return CommandResult::ok;
      if (a.state != DriveState::ready && a.state != DriveState::quick_stop) {
        return CommandResult::invalid_state;
      }
      // Enabling starts the watchdog afresh: the host has this long to send a heartbeat.
      heartbeat();
      break;
    case AxisRequest::disable:
      if (!bridge_on(a.state)) return CommandResult::ok;
      if (a.state == DriveState::fault_reaction) return CommandResult::invalid_state;
      break;
    case AxisRequest::home: {
      if (a.faults != 0) return CommandResult::faulted;
      if (a.state == DriveState::operating) {
        // An enabled axis homes from rest and operates again afterwards; not while a motion
        // runs or waits to start (the tick checks the same).
        TrajectoryRunner::Mode mode{};
        read_consistent([&] { mode = axes_[i].reference().mode(); });
        if (mode != TrajectoryRunner::Mode::hold || !axes_[i].motion_queue_empty()) {
          return CommandResult::busy;
        }
      } else if (a.state != DriveState::disabled && a.state != DriveState::ready) {
        return CommandResult::invalid_state;
      }
      // A search turns the bridge on: like enabling, it starts the watchdog afresh.
      if (config_.axes[i].homing_method != HomingMethod::none) heartbeat();
      break;
    }
    case AxisRequest::quick_stop:
      if (a.state != DriveState::operating && a.state != DriveState::homing) {
        return bridge_on(a.state) ? CommandResult::ok : CommandResult::invalid_state;
      }
      break;
    case AxisRequest::clear_faults:
      // Nothing to clear (not latched, or none of the selected faults): done.
      if (a.state != DriveState::fault || (a.faults & clear_mask) == 0) return CommandResult::ok;
      break;
  }
  return axes_[i].post_request(r, clear_mask) ? CommandResult::ok : CommandResult::busy;
}

std::uint32_t Controller::persisting_faults(AxisId axis, std::uint32_t mask) const {
  if (check_axis(axis) != CommandResult::ok) return 0;
  const ControllerStatus s = status();
  const std::uint32_t latched = s.axes[axis_index(axis)].faults & mask;
  std::uint32_t persisting = 0;
  // The same tests as the tick's (Controller::tick, Axis::apply_request), on the last tick's
  // inputs.
  const bool heartbeat_expired =
      static_cast<std::uint32_t>(s.now_us) - last_heartbeat_us_.load(std::memory_order_acquire) >
      heartbeat_timeout_us_;
  if (heartbeat_expired) persisting |= latched & fault::heartbeat_lost;
  if (s.gpio_in & gpio_in::emergency_stop) persisting |= latched & fault::emergency_stop;
  return persisting;
}

CommandResult Controller::request_all(AxisRequest r, std::uint32_t clear_mask) {
  CommandResult first_error = CommandResult::ok;
  bool any_ok = false;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (!config_.axes[i].fitted) continue;
    const CommandResult c = request(static_cast<AxisId>(i), r, clear_mask);
    if (c == CommandResult::ok) {
      any_ok = true;
    } else if (first_error == CommandResult::ok) {
      first_error = c;
    }
  }
  return any_ok ? CommandResult::ok : first_error;
}

CommandResult Controller::check_motion(AxisId axis, const AxisStatus& s) const {
  if (const auto c = check_axis(axis); c != CommandResult::ok) return c;
  if (s.faults != 0) return CommandResult::faulted;
  if (s.state != DriveState::operating) return CommandResult::not_operating;
  if (axes_[axis_index(axis)].motion_queue_full()) return CommandResult::busy;
  return CommandResult::ok;
}

MotionLimits Controller::command_limits(std::size_t i, double v_rad_s, double a_rad_s2) const {
  const AxisConfig& c = config_.axes[i];
  const double v =
      (v_rad_s > 0.0 && v_rad_s < c.max_velocity_rad_s) ? v_rad_s : c.max_velocity_rad_s;
  const double a =
      (a_rad_s2 > 0.0 && a_rad_s2 < c.max_accel_rad_s2) ? a_rad_s2 : c.max_accel_rad_s2;
  return MotionLimits{v * counts_per_rad_[i], a * counts_per_rad_[i]};
}

MotionState Controller::predict_counts(std::size_t i, std::uint32_t at_tick) const {
  const MainAxis& m = main_[i];
  const Axis& a = axes_[i];
  const bool queued = !a.motion_queue_empty();
  TrajectoryRunner::Mode mode{};
  std::uint32_t plan_id = 0;
  std::int64_t p = 0, v = 0;
  std::uint32_t now = 0;
  read_consistent([&] {
    mode = a.reference().mode();
    plan_id = a.plan_id();
    p = a.reference().position_q32();
    v = a.reference().velocity_q32();
    now = tick_.load(std::memory_order_relaxed);
  });
  if (m.posted && (queued || (mode == TrajectoryRunner::Mode::profile && plan_id == m.plan_id))) {
    return m.profile.state_at_tick(at_tick - m.start_tick);
  }
  const double pos = static_cast<double>(p) / kQ32;
  const double vel = static_cast<double>(v) / kQ32;
  if (mode == TrajectoryRunner::Mode::hold) return MotionState{pos, 0.0};
  // A ramp (not expected while operating a position axis): constant-velocity extrapolation.
  return MotionState{pos + vel * static_cast<double>(at_tick - now), vel};
}

std::uint32_t Controller::start_tick_for(std::uint32_t earliest, std::size_t n) const {
  const std::size_t fits = n >= kMaxStartsPerTick ? 0 : kMaxStartsPerTick - n;
  std::uint32_t t = earliest;
  for (std::size_t k = 0; k < start_book_.size(); ++k, ++t) {
    const StartBook& b = start_book_[t % start_book_.size()];
    if (b.tick != t || b.starts <= fits) return t;
  }
  return t;  // the whole book is full of starts: not reached with six axes
}

void Controller::post_profile(std::size_t i, const TickProfile& p, std::uint32_t start_tick,
                              double target_counts, MotionLimits limits) {
  StartBook& b = start_book_[start_tick % start_book_.size()];
  if (b.tick != start_tick) b = StartBook{start_tick, 0};
  ++b.starts;
  Axis& a = axes_[i];
  PendingMotion& slot = a.next_motion_slot();
  slot.profile = to_fixed(p);
  slot.start_tick = start_tick;
  slot.plan_id = next_plan_id_;
  slot.is_ramp = false;
  a.commit_motion();
  MainAxis& m = main_[i];
  m.profile = p;
  m.start_tick = start_tick;
  m.plan_id = next_plan_id_++;
  m.posted = true;
  m.target_counts = target_counts;
  m.limits = limits;
}

CommandResult Controller::move_to(AxisId axis, double target_rad, double max_velocity_rad_s,
                                  double max_accel_rad_s2, double* duration_s) {
  if (!finite(target_rad) || !finite(max_velocity_rad_s) || !finite(max_accel_rad_s2)) {
    return CommandResult::invalid_argument;
  }
  const ControllerStatus s = status();
  const std::size_t i = axis_index(axis);
  if (i >= kAxisCount) return CommandResult::invalid_axis;
  if (const auto c = check_motion(axis, s.axes[i]); c != CommandResult::ok) return c;
  const AxisConfig& cfg = config_.axes[i];
  if (cfg.kind != AxisKind::position) return CommandResult::wrong_axis_kind;
  if (target_rad < cfg.soft_min_rad || target_rad > cfg.soft_max_rad) {
    return CommandResult::out_of_limits;
  }
  const std::uint32_t start_tick = start_tick_for(s.tick + config_.plan_latency_ticks, 1);
  const MotionState from = predict_counts(i, start_tick);
  const double target_counts = target_rad * counts_per_rad_[i];
  const MotionLimits lim = command_limits(i, max_velocity_rad_s, max_accel_rad_s2);
  const auto plan = plan_move({from.position, from.velocity * config_.servo_hz}, target_counts, lim,
                              config_.servo_hz);
  if (!plan.ok()) return CommandResult::invalid_argument;
  post_profile(i, *plan.value, start_tick, target_counts, lim);
  if (duration_s != nullptr) *duration_s = plan.value->duration_s();
  return CommandResult::ok;
}

CommandResult Controller::saccade(std::span<const SaccadeTarget> targets, double* duration_s) {
  if (targets.empty() || targets.size() > kAxisCount) return CommandResult::invalid_argument;
  const ControllerStatus s = status();
  std::array<AxisMove, kAxisCount> moves{};
  std::array<TickProfile, kAxisCount> profiles{};
  std::uint32_t seen = 0;
  const std::uint32_t start_tick =
      start_tick_for(s.tick + config_.plan_latency_ticks, targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const std::size_t i = axis_index(targets[k].axis);
    if (i >= kAxisCount) return CommandResult::invalid_axis;
    if (seen & (1u << i)) return CommandResult::invalid_argument;  // axis twice
    seen |= 1u << i;
    if (const auto c = check_motion(targets[k].axis, s.axes[i]); c != CommandResult::ok) return c;
    const AxisConfig& cfg = config_.axes[i];
    if (cfg.kind != AxisKind::position) return CommandResult::wrong_axis_kind;
    const double t = targets[k].target_rad;
    if (!finite(t)) return CommandResult::invalid_argument;
    if (t < cfg.soft_min_rad || t > cfg.soft_max_rad) return CommandResult::out_of_limits;
    const MotionState from = predict_counts(i, start_tick);
    moves[k] = AxisMove{{from.position, from.velocity * config_.servo_hz},
                        t * counts_per_rad_[i],
                        command_limits(i, 0.0, 0.0)};
  }
  const auto info = plan_synchronized(std::span(moves.data(), targets.size()), config_.servo_hz,
                                      std::span(profiles.data(), targets.size()));
  if (!info.ok()) return CommandResult::invalid_argument;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    post_profile(axis_index(targets[k].axis), profiles[k], start_tick, moves[k].target,
                 moves[k].limits);
  }
  if (duration_s != nullptr) {
    *duration_s = static_cast<double>(info.value->total_ticks) / config_.servo_hz;
  }
  return CommandResult::ok;
}

CommandResult Controller::set_velocity(AxisId axis, double velocity_rad_s,
                                       double max_accel_rad_s2) {
  if (!finite(velocity_rad_s) || !finite(max_accel_rad_s2)) return CommandResult::invalid_argument;
  const ControllerStatus s = status();
  const std::size_t i = axis_index(axis);
  if (i >= kAxisCount) return CommandResult::invalid_axis;
  if (const auto c = check_motion(axis, s.axes[i]); c != CommandResult::ok) return c;
  const AxisConfig& cfg = config_.axes[i];
  if (std::fabs(velocity_rad_s) > cfg.max_velocity_rad_s) return CommandResult::out_of_limits;
  const double k = counts_per_rad_[i];
  if (cfg.kind == AxisKind::velocity) {
    Axis& a = axes_[i];
    PendingMotion& slot = a.next_motion_slot();
    slot.is_ramp = true;
    slot.ramp_velocity_q32 = std::llround(velocity_rad_s * k / config_.servo_hz * kQ32);
    // A lower acceleration than the axis limit may be asked for, never a higher one.
    slot.ramp_accel_q32 = a.tuning().ramp_accel_q32;
    if (max_accel_rad_s2 > 0.0 && max_accel_rad_s2 < cfg.max_accel_rad_s2) {
      slot.ramp_accel_q32 = std::max<std::int64_t>(
          1, std::llround(max_accel_rad_s2 * k / (config_.servo_hz * config_.servo_hz) * kQ32));
    }
    slot.plan_id = next_plan_id_++;
    a.commit_motion();
    main_[i].posted = false;
    return CommandResult::ok;
  }
  // Position axis: jog towards the soft limit at that speed (the planner stops it there), or
  // stop as soon as the limits allow.
  const std::uint32_t start_tick = start_tick_for(s.tick + config_.plan_latency_ticks, 1);
  const MotionState from = predict_counts(i, start_tick);
  const MotionLimits lim = command_limits(i, std::fabs(velocity_rad_s), max_accel_rad_s2);
  double target = 0.0;
  if (velocity_rad_s > 0.0) {
    target = cfg.soft_max_rad * k;
  } else if (velocity_rad_s < 0.0) {
    target = cfg.soft_min_rad * k;
  } else {
    const double v = from.velocity * config_.servo_hz;  // counts/s
    target = from.position + v * std::fabs(v) / (2.0 * lim.max_acceleration);
    target = std::clamp(target, cfg.soft_min_rad * k, cfg.soft_max_rad * k);
  }
  const auto plan =
      plan_move({from.position, from.velocity * config_.servo_hz}, target,
                velocity_rad_s == 0.0 ? command_limits(i, 0.0, 0.0) : lim, config_.servo_hz);
  if (!plan.ok()) return CommandResult::invalid_argument;
  post_profile(i, *plan.value, start_tick, target, lim);
  return CommandResult::ok;
}

void Controller::service() {
  drain_odometry(odometry_queue_.published());
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (!axes_[i].take_motion_late()) continue;
    const MainAxis m = main_[i];
    if (!m.posted) continue;
    const ControllerStatus s = status();
    if (s.axes[i].state != DriveState::operating) continue;
    // The queue was dropped: the reference continues whatever it was doing; replan from it.
    main_[i].posted = false;
    const std::uint32_t start_tick = start_tick_for(s.tick + 2 * config_.plan_latency_ticks, 1);
    const MotionState from = predict_counts(i, start_tick);
    const auto plan = plan_move({from.position, from.velocity * config_.servo_hz}, m.target_counts,
                                m.limits, config_.servo_hz);
    if (plan.ok()) post_profile(i, *plan.value, start_tick, m.target_counts, m.limits);
  }
}

}  // namespace vergence::fw
