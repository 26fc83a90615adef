// The parts of an axis that run rarely (requests, faults, homing events); the per-tick path is
// inline in axis.hpp.
#include "vergence/fw/axis.hpp"

#include "vergence/fw/tick_sync.hpp"

namespace vergence::fw {

const char* to_string(DriveState state) {
  switch (state) {
    case DriveState::disabled:
      return "disabled";
    case DriveState::homing:
      return "homing";
    case DriveState::ready:
      return "ready";
    case DriveState::operating:
      return "operating";
    case DriveState::quick_stop:
      return "quick_stop";
    case DriveState::fault_reaction:
      return "fault_reaction";
    case DriveState::fault:
      return "fault";
  }
  return "unknown";
}

void Axis::reset(const AxisTuning& tuning, std::uint16_t raw_counts, bool homed_at_boot,
                 std::uint32_t initial_faults, std::size_t index) {
  t_ = tuning;
  enable_bit_ = gpio_out::axis_enable(index);
  last_raw_ = raw_counts;
  delta_counts_ = 0;
  homed_ = homed_at_boot || tuning.homing_method == HomingMethod::none ||
           tuning.kind == AxisKind::velocity;
  position_counts_ =
      homed_ && tuning.homing_method == HomingMethod::none ? tuning.homing_offset_counts : 0;
  pos_est_q16_ = position_counts_ * kQ16One;
  vel_est_q16_ = 0;
  integrator_q31_ = 0;
  duty_q15_ = 0;
  effort_ticks_ = 0;
  stop_ticks_ = 0;
  set_faults(0);
  hold_here();
  enter_idle();
  if (!t_.fitted) set_state(DriveState::disabled);  // and it stays there (apply_request)
  request_.store(0, std::memory_order_relaxed);
  mail_.store(0, std::memory_order_relaxed);
  const std::uint32_t tail = q_tail_.load(std::memory_order_relaxed);
  q_head_.store(tail, std::memory_order_relaxed);
  q_free_.store(tail, std::memory_order_relaxed);  // hold_here() above: no profile runs
  motion_late_.store(false, std::memory_order_relaxed);
  if (initial_faults != 0) raise(initial_faults);
}

void Axis::raise(std::uint32_t bits) {
  // faults_ is set without set_faults(), and the state below without set_state(), so that
  // output_bits_ is updated once, at the end (the heartbeat watchdog raises a fault on every
  // axis in one tick; enter_fault() and start_controlled_stop() here cost that tick 18 more).
  const std::uint32_t fresh = bits & ~faults_;
  faults_ |= bits;
  if (bits & fault::encoder_jump) homed_ = false;
  if (fresh == 0 && state_ == DriveState::fault) return;  // nothing changed
  constexpr std::uint32_t kControlledStop =
      fault::heartbeat_lost | fault::homing_failed | fault::limit_switch;
  const bool immediate = (bits & ~kControlledStop) != 0;
  if (immediate || !bridge_on(state_)) {
    state_ = DriveState::fault;
    integrator_q31_ = 0;
    hold_here();
  } else if (state_ != DriveState::fault_reaction) {
    state_ = DriveState::fault_reaction;
    stop_ticks_ = 0;
    runner_.ramp(0, t_.quick_stop_decel_q32);
  }
  update_output_bits();
}

void Axis::raise_alarms(const TickConditions& c) {
  if (!t_.fitted) return;  // an axis that is not fitted never drives, never faults
  if (c.emergency_stop) raise(fault::emergency_stop);
  if (c.heartbeat_expired && bridge_on(state_) && state_ != DriveState::fault_reaction) {
    raise(fault::heartbeat_lost);
  }
}

void Axis::take_mail(const TickConditions& c) {
  // The exchange orders this tick's reads after the main loop's writes that came with the
  // mail, and a mail posted after it is kept for the next tick.
  tick_sync::exchange(mail_, 0u);
  if (tick_sync::load_acquire(request_) != 0) {
    apply_request(static_cast<AxisRequest>(request_.load(std::memory_order_relaxed)), c);
    tick_sync::store_release(request_, std::uint8_t{0});
  }
  const std::uint32_t head = q_head_.load(std::memory_order_relaxed);  // the tick's own
  const std::uint32_t tail = tick_sync::load_acquire(q_tail_);
  if (head != tail) apply_motion(c, head, tail);
}

void Axis::start_waiting(const TickConditions& c) {
  // The reminder's start tick has come. Started at once if the axis still operates and no
  // mail came since this tick read the reminder (the emulator's main loop is another
  // thread); its slot was read (acquired) when the reminder was set. Otherwise the general
  // path decides (it drops the queue of an axis that stopped operating).
  if (state_ == DriveState::operating && tick_sync::replace_seen(mail_, kMailWaiting, 0u)) {
    start_profile(*waiting_, q_head_.load(std::memory_order_relaxed));
    return;
  }
  take_mail(c);
}

[[gnu::always_inline]] inline void Axis::mail_again_if_queued(std::uint32_t head) {
  // One motion is taken a tick; with more in the queue the next tick looks again. The mail
  // word is 0 here (this tick cleared it); a mail the main loop posted since is kept.
  if (head == q_tail_.load(std::memory_order_relaxed)) return;
  tick_sync::replace_seen(mail_, 0u, 1u);
}

[[gnu::always_inline]] inline void Axis::start_profile(const PendingMotion& m, std::uint32_t head) {
  // m is the slot at the head of the queue. The runner reads the profile in it: every slot
  // before it is free from now on.
  runner_.start(m.profile);
  active_plan_id_ = m.plan_id;
  tick_sync::fence_release();  // one barrier for both stores
  q_head_.store(head + 1, std::memory_order_relaxed);
  q_free_.store(head, std::memory_order_relaxed);
  mail_again_if_queued(head + 1);
}

void Axis::apply_request(AxisRequest r, const TickConditions& c) {
  if (!t_.fitted) return;  // the main loop refuses these too (not_fitted)
  switch (r) {
    case AxisRequest::none:
      return;
    case AxisRequest::enable:
      if (homed_ && faults_ == 0 &&
          (state_ == DriveState::ready || state_ == DriveState::quick_stop)) {
        if (state_ == DriveState::ready) {
          hold_here();
          integrator_q31_ = 0;
        } else {
          // From a quick stop: keep the reference where the stop left it.
          runner_.hold(runner_.position_q32());
        }
        effort_ticks_ = 0;
        set_state(DriveState::operating);
      }
      return;
    case AxisRequest::disable:
      if (state_ == DriveState::homing || state_ == DriveState::operating ||
          state_ == DriveState::quick_stop) {
        if (state_ == DriveState::homing) homed_ = false;
        enter_idle();
      }
      return;
    case AxisRequest::home: {
      // An enabled axis homes too, from where it holds at rest (not while a motion runs or
      // waits), and operates again afterwards; an idle one ends ready.
      const bool from_operating =
          state_ == DriveState::operating && runner_.mode() == TrajectoryRunner::Mode::hold &&
          q_head_.load(std::memory_order_relaxed) == tick_sync::load_acquire(q_tail_);
      if (faults_ != 0 ||
          !(state_ == DriveState::disabled || state_ == DriveState::ready || from_operating)) {
        return;
      }
      if (t_.homing_method == HomingMethod::none) {
        const std::int64_t offset = t_.homing_offset_counts - position_counts_;
        position_counts_ += offset;
        pos_est_q16_ += offset * kQ16One;
        homed_ = true;
        hold_here();
        if (!from_operating) enter_idle();
        return;
      }
      homed_ = false;
      homing_resume_ = from_operating;
      hold_here();
      if (!from_operating) integrator_q31_ = 0;  // an operating axis keeps what holds it
      homing_phase_ = HomingPhase::search;
      homing_start_counts_ = position_counts_;
      prev_index_ = true;  // an index already high at the start is not an edge
      runner_.ramp(t_.homing_velocity_q32, t_.ramp_accel_q32);
      set_state(DriveState::homing);
      return;
    }
    case AxisRequest::quick_stop:
      if (state_ == DriveState::operating || state_ == DriveState::homing) {
        if (state_ == DriveState::homing) homed_ = false;
        start_controlled_stop(DriveState::quick_stop);
      }
      return;
    case AxisRequest::clear_faults: {
      if (state_ != DriveState::fault) return;
      // Faults outside the mask stay; so do those whose cause is still present.
      std::uint32_t keep = faults_ & ~clear_mask_.load(std::memory_order_relaxed);
      if (c.heartbeat_expired) keep |= faults_ & fault::heartbeat_lost;
      if (c.emergency_stop) keep |= faults_ & fault::emergency_stop;
      set_faults(keep);
      if (faults_ == 0) enter_idle();
      return;
    }
  }
}

[[gnu::always_inline]] inline void Axis::apply_motion(const TickConditions& c, std::uint32_t head,
                                                      std::uint32_t tail) {
  if (state_ != DriveState::operating) {
    // Dropped: no longer operating. The runner holds or ramps to a stop then, and neither
    // reads a profile, so every slot is free.
    tick_sync::store_release(q_head_, tail);
    tick_sync::store_release(q_free_, tail);
    return;
  }
  const PendingMotion& m = queue_[head % kMotionQueueDepth];
  if (m.is_ramp) {
    runner_.ramp(m.ramp_velocity_q32, m.ramp_accel_q32);
    active_plan_id_ = m.plan_id;
    tick_sync::store_release(q_head_, head + 1);
    tick_sync::store_release(q_free_, head + 1);  // a ramp reads no profile
    mail_again_if_queued(head + 1);
    return;
  }
  const auto ahead = static_cast<std::int32_t>(m.start_tick - c.tick);
  if (ahead > 0) {
    // Not yet: the old reference runs until the planned start tick, and the tick looks
    // again only then (start_waiting), or when more mail comes: only if none came since
    // take_mail() cleared the word (the main loop may run on another thread in the
    // emulator; that mail is taken next tick, and sets the reminder again).
    waiting_start_tick_ = m.start_tick;
    waiting_ = &m;
    tick_sync::replace_seen(mail_, 0u, kMailWaiting);
    return;
  }
  if (ahead < 0) {
    // Too late to start without a jump; the main loop replans from the current state. A
    // profile still running from an earlier slot keeps that slot (q_free_ stays).
    tick_sync::store_release(motion_late_, true);
    tick_sync::store_release(q_head_, tail);
    if (runner_.mode() != TrajectoryRunner::Mode::profile) {
      tick_sync::store_release(q_free_, tail);
    }
    return;
  }
  start_profile(m, head);
}

void Axis::homing_step(std::uint32_t gpio, std::size_t i) {
  if (homing_phase_ == HomingPhase::stopping) {
    if (runner_.at_rest()) {
      homed_ = true;
      if (homing_resume_) {
        runner_.hold(runner_.position_q32());  // hold where the search stopped
        set_state(DriveState::operating);
      } else {
        enter_idle();
      }
    }
    return;
  }
  bool found = false;
  switch (t_.homing_method) {
    case HomingMethod::index_pulse: {
      const bool index = (gpio & gpio_in::index_pulse(i)) != 0;
      found = index && !prev_index_;
      prev_index_ = index;
      break;
    }
    case HomingMethod::limit_negative:
      found = (gpio & gpio_in::limit_negative(i)) != 0;
      break;
    case HomingMethod::limit_positive:
      found = (gpio & gpio_in::limit_positive(i)) != 0;
      break;
    case HomingMethod::none:
      found = true;
      break;
  }
  if (found) {
    // Re-zero without moving: the event position becomes homing_offset; the reference, the
    // observer and the measured position shift together so the loop sees no step.
    const std::int64_t offset = t_.homing_offset_counts - position_counts_;
    position_counts_ += offset;
    pos_est_q16_ += offset * kQ16One;
    runner_.shift(offset * (std::int64_t{1} << 32));
    runner_.ramp(0, t_.ramp_accel_q32);
    homing_phase_ = HomingPhase::stopping;
    return;
  }
  const std::int64_t travelled = position_counts_ - homing_start_counts_;
  if (travelled > t_.homing_max_travel_counts || travelled < -t_.homing_max_travel_counts) {
    raise(fault::homing_failed);
  }
}

}  // namespace vergence::fw
