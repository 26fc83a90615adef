// One axis of the servo core: encoder unwrapping, tracking observer, drive state machine,
// homing, fault detection and the cascaded position → velocity loop. tick() is the per-axis
// work of the servo interrupt: constant time, no division, no allocation.
//
// Drive states (CiA 402 in spirit; docs/firmware.md has the diagram):
//   disabled --home--> homing --found--> ready --enable--> operating
//   operating (at rest) --home--> homing --found--> operating
//   operating --quick_stop--> quick_stop --(at rest, holds)--enable--> operating
//   any driving state --fault--> fault_reaction (controlled stop) or fault (bridge off at once)
//   fault --clear (causes gone)--> ready (homed) / disabled (not homed)
// Bridge (power stage) on in: homing, operating, quick_stop, fault_reaction.
//
// Threading: tick() runs in the servo interrupt; the main loop talks to it only through
// post_request() and post_motion() (single-slot mailboxes with atomic flags) and reads state
// under the controller's sequence lock.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "vergence/fw/axis_config.hpp"
#include "vergence/fw/faults.hpp"
#include "vergence/fw/fixed.hpp"
#include "vergence/fw/hal.hpp"
#include "vergence/fw/trajectory_runner.hpp"

namespace vergence::fw {

enum class DriveState : std::uint8_t {
  disabled = 0,        ///< bridge off, not homed
  homing = 1,          ///< bridge on, searching the index or switch
  ready = 2,           ///< bridge off, homed (position valid)
  operating = 3,       ///< bridge on, following commands
  quick_stop = 4,      ///< bridge on, stopping at the quick-stop deceleration, then holding
  fault_reaction = 5,  ///< bridge on, controlled stop after a fault, then fault
  fault = 6,           ///< bridge off, latched until cleared
};
const char* to_string(DriveState state);

VERGENCE_FW_HOT constexpr bool bridge_on(DriveState s) {
  return s == DriveState::homing || s == DriveState::operating || s == DriveState::quick_stop ||
         s == DriveState::fault_reaction;
}

/// Requests the main loop posts to an axis; the tick applies them (and ignores those that do
/// not apply to the current state; the main loop checks first to answer the host).
enum class AxisRequest : std::uint8_t {
  none = 0,
  enable = 1,
  disable = 2,
  home = 3,
  quick_stop = 4,
  clear_faults = 5,
};

/// Global conditions the controller evaluates once per tick for all axes.
struct TickConditions {
  std::uint32_t tick = 0;          ///< servo tick counter
  bool heartbeat_expired = false;  ///< host heartbeat older than the timeout
  bool emergency_stop = false;     ///< e-stop input active
  /// The limit-switch bits of the GPIO input word (every axis' switches), 0 while all are
  /// open: each axis tests this first.
  std::uint32_t limit_switches = 0;
};

/// A motion the main loop hands to the tick: a profile to start at a given tick, or a
/// velocity ramp (velocity axes).
struct PendingMotion {
  FixedProfile profile{};
  std::uint32_t start_tick = 0;
  std::uint32_t plan_id = 0;
  bool is_ramp = false;
  std::int64_t ramp_velocity_q32 = 0;
  std::int64_t ramp_accel_q32 = 0;
};

class Axis {
 public:
  /// Installs tuning (main loop, before the tick runs or while the axis is not driving) and
  /// resets the state. `raw_counts` is the current hardware counter, taken as position 0.
  /// `index` is the axis' place in the controller (its enable output is bit `index`).
  void reset(const AxisTuning& tuning, std::uint16_t raw_counts, bool homed_at_boot,
             std::uint32_t initial_faults, std::size_t index = 0);
  /// Replaces the tuning without touching the state (parameter writes in the main loop).
  void set_tuning(const AxisTuning& tuning) { t_ = tuning; }
  const AxisTuning& tuning() const { return t_; }

  // --- main loop side -------------------------------------------------------------------
  /// Posts a request; false if the previous one has not been taken yet (retry next poll).
  /// clear_mask: for AxisRequest::clear_faults, the fault bits to clear (those whose cause
  /// is gone; the others stay latched).
  bool post_request(AxisRequest r, std::uint32_t clear_mask = fault::kAll) {
    // Only the main loop posts, the tick only takes: with no request pending the mask cannot
    // be read before the request that carries it is published (release below, acquire in
    // the tick).
    if (request_pending()) return false;
    clear_mask_.store(clear_mask, std::memory_order_relaxed);
    std::uint8_t expected = 0;
    if (!request_.compare_exchange_strong(expected, static_cast<std::uint8_t>(r),
                                          std::memory_order_acq_rel)) {
      return false;
    }
    mail_.store(1, std::memory_order_release);
    return true;
  }
  bool request_pending() const { return request_.load(std::memory_order_acquire) != 0; }
  /// Motions go through a small queue (the tick applies each at its start tick). Fill
  /// next_motion_slot(), then commit_motion(); only while !motion_queue_full(). A started
  /// profile is read from its slot (TrajectoryRunner::start), so the tick frees that slot only
  /// when the next motion takes over: up to kMotionQueueDepth - 1 motions wait behind it.
  bool motion_queue_full() const {
    return q_tail_.load(std::memory_order_relaxed) - q_free_.load(std::memory_order_acquire) >=
           kMotionQueueDepth;
  }
  bool motion_queue_empty() const {
    return q_tail_.load(std::memory_order_relaxed) == q_head_.load(std::memory_order_acquire);
  }
  PendingMotion& next_motion_slot() {
    return queue_[q_tail_.load(std::memory_order_relaxed) % kMotionQueueDepth];
  }
  void commit_motion() {
    q_tail_.store(q_tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    mail_.store(1, std::memory_order_release);
  }
  /// True (once) if the tick dropped the queue because a motion's start tick had passed.
  bool take_motion_late() { return motion_late_.exchange(false, std::memory_order_acq_rel); }

  // --- tick side -------------------------------------------------------------------------
  /// The e-stop and heartbeat faults, for a tick in which either condition holds (the
  /// controller calls this for every axis before their ticks, so the ticks need not test them).
  void raise_alarms(const TickConditions& c);
  /// Runs one tick of this axis; returns the signed PWM duty (Q15, direction applied).
  VERGENCE_FW_HOT std::int16_t tick(std::uint16_t raw_counts, std::uint32_t gpio, std::size_t i,
                                    const TickConditions& c);

  // --- state (read under the controller's sequence lock) ---------------------------------
  DriveState state() const { return state_; }
  /// This axis' share of the servo outputs: its enable bit while bridge_on(), the status LED
  /// while operating, the fault LED while a fault is latched (kept with the state and the
  /// faults, so the tick ORs one word per axis).
  std::uint32_t output_bits() const { return output_bits_; }
  std::uint32_t faults() const { return faults_; }
  bool homed() const { return homed_; }
  std::int64_t position_counts() const { return position_counts_; }
  std::int64_t position_estimate_q16() const { return pos_est_q16_; }
  std::int32_t velocity_estimate_q16() const { return vel_est_q16_; }
  std::int32_t delta_counts() const { return delta_counts_; }
  std::int16_t duty_q15() const { return duty_q15_; }
  std::int32_t integrator_q31() const { return integrator_q31_; }
  const TrajectoryRunner& reference() const { return runner_; }
  std::uint32_t plan_id() const { return active_plan_id_; }
  bool at_rest() const { return runner_.at_rest(); }

 private:
  static constexpr std::uint32_t kMotionQueueDepth = 4;  // a power of two: the index is a mask
  enum class HomingPhase : std::uint8_t { search, stopping };

  VERGENCE_FW_HOT void hold_here() { runner_.hold(pos_est_q16_ * kQ16One); }
  /// Every change of state_ and faults_ goes through these, which keep output_bits_ with them
  /// (raise(), which changes both, sets them directly and updates once).
  void set_state(DriveState s) {
    state_ = s;
    update_output_bits();
  }
  void set_faults(std::uint32_t f) {
    faults_ = f;
    update_output_bits();
  }
  void update_output_bits() {
    output_bits_ = (bridge_on(state_) ? enable_bit_ : 0u) |
                   (state_ == DriveState::operating ? gpio_out::status_led : 0u) |
                   (faults_ != 0 ? gpio_out::fault_led : 0u);
  }
  void enter_idle() {
    set_state(homed_ ? DriveState::ready : DriveState::disabled);
    integrator_q31_ = 0;
  }
  void enter_fault() {
    set_state(DriveState::fault);
    integrator_q31_ = 0;
  }
  void start_controlled_stop(DriveState next) {
    set_state(next);
    stop_ticks_ = 0;
    runner_.ramp(0, t_.quick_stop_decel_q32);
  }
  void raise(std::uint32_t bits);
  void take_mail(const TickConditions& c);
  void start_waiting(const TickConditions& c);
  void mail_again_if_queued(std::uint32_t head);
  void start_profile(const PendingMotion& m, std::uint32_t head);
  void apply_request(AxisRequest r, const TickConditions& c);
  void apply_motion(const TickConditions& c, std::uint32_t head, std::uint32_t tail);
  void homing_step(std::uint32_t gpio, std::size_t i);
  VERGENCE_FW_HOT std::int32_t control(bool position_loop);

  AxisTuning t_{};
  DriveState state_ = DriveState::disabled;
  std::uint32_t output_bits_ = 0;  ///< see output_bits(); set_state(), set_faults()
  std::uint32_t enable_bit_ = 1;   ///< gpio_out::axis_enable(index)
  std::uint32_t faults_ = 0;
  bool homed_ = false;
  // Encoder and observer.
  std::uint16_t last_raw_ = 0;
  std::int32_t delta_counts_ = 0;
  std::int64_t position_counts_ = 0;
  std::int64_t pos_est_q16_ = 0;
  std::int32_t vel_est_q16_ = 0;
  // Loop.
  TrajectoryRunner runner_{};
  std::int32_t integrator_q31_ = 0;
  std::int16_t duty_q15_ = 0;
  std::uint32_t effort_ticks_ = 0;
  std::uint32_t stop_ticks_ = 0;
  // Homing.
  HomingPhase homing_phase_ = HomingPhase::search;
  bool prev_index_ = false;
  bool homing_resume_ = false;  ///< homing started from operating: operate again when homed
  std::int64_t homing_start_counts_ = 0;
  // Mailboxes.
  // Set by the main loop with every request and motion, so the tick looks at one word; the
  // tick clears it when it takes the mail (and sets it again while a motion waits).
  // The tick's own reminder is kMailWaiting: a motion waits for waiting_start_tick_.
  static constexpr std::uint32_t kMailWaiting = 2;
  std::atomic<std::uint32_t> mail_{0};
  std::uint32_t waiting_start_tick_ = 0;    // tick side only: the reminder's start tick
  const PendingMotion* waiting_ = nullptr;  // and its slot
  std::atomic<std::uint8_t> request_{0};
  std::atomic<std::uint32_t> clear_mask_{fault::kAll};  // with AxisRequest::clear_faults
  std::array<PendingMotion, kMotionQueueDepth> queue_{};
  std::atomic<std::uint32_t> q_head_{0};  // next slot to apply; written by the tick
  std::atomic<std::uint32_t> q_tail_{0};  // next slot to fill; written by the main loop
  // Slots before this one are free for the main loop; the running profile's slot is not
  // (written by the tick).
  std::atomic<std::uint32_t> q_free_{0};
  std::atomic<bool> motion_late_{false};
  std::uint32_t active_plan_id_ = 0;
};

static_assert(round_shift16(kEffortLimitMaxQ31) == kPwmDutyFullScale &&
                  round_shift16(-kEffortLimitMaxQ31) == -kPwmDutyFullScale,
              "the largest effort must round to a duty within full scale");

// ------------------------------------------------------------------------------------------
// The tick, inline so that the controller's loop over six axes is one straight function.

VERGENCE_FW_HOT std::int32_t Axis::control(bool position_loop) {
  const std::int32_t v_ref_q16 = saturate_i32(runner_.velocity_q32() >> 16);
  std::int32_t v_cmd = v_ref_q16;
  if (position_loop) {
    const std::int32_t pos_err_q16 = saturate_i32((runner_.position_q32() >> 16) - pos_est_q16_);
    // |err| > limit as one unsigned compare (as for the encoder jump; 0 <= limit < 2^31).
    const auto fe = static_cast<std::uint32_t>(t_.following_error_q16);
    if (static_cast<std::uint32_t>(pos_err_q16) + fe > 2u * fe) {
      raise(fault::following_error);
      return 0;
    }
    v_cmd = saturate_i32(std::int64_t{v_cmd} + t_.position_kp.apply(pos_err_q16));
  }
  v_cmd = clamp_symmetric(v_cmd, t_.velocity_command_limit_q16);
  const std::int32_t v_err = sub_sat(v_cmd, vel_est_q16_);
  std::int64_t p_and_ff = t_.velocity_kp.apply(v_err);
  // Feed-forward terms are skipped when their gains are zero (the default): one test.
  if (t_.feed_forward) [[unlikely]] {
    p_and_ff += t_.velocity_ff.apply(v_ref_q16) +
                t_.accel_ff.apply(saturate_i32(runner_.acceleration_q32() >> 8));
  }
  const std::int32_t limit = t_.effort_limit_q31;
  // Saturated to int32 so the compares below are 32-bit; they give the same answers as on the
  // 64-bit sum, since 0 <= limit <= INT32_MAX.
  const std::int32_t unsaturated = saturate_i32(p_and_ff + integrator_q31_);
  // Anti-windup: integrate only when the output is not saturated in the direction of the
  // increment (conditional integration), and clamp the integrator itself.
  const std::int64_t increment = t_.velocity_ki.apply(v_err);
  std::int32_t integrator = integrator_q31_;  // a local: stored once, not reloaded
  if (!((unsaturated >= limit && increment > 0) || (unsaturated <= -limit && increment < 0))) {
    integrator = clamp_symmetric_i32(std::int64_t{integrator} + increment, t_.integrator_limit_q31);
    integrator_q31_ = integrator;
  }
  // The output clamp and the at-limit test in one: |sum| >= limit is the clamp's own
  // compare (the same as clamp_symmetric_i32 followed by |out| >= limit).
  const std::int32_t sum = saturate_i32(p_and_ff + integrator);
  if (sum > -limit && sum < limit) [[likely]] {
    effort_ticks_ = 0;
    return sum;
  }
  if (++effort_ticks_ > t_.effort_timeout_ticks) {
    raise(fault::effort_limit);  // disables at once: no drive from this tick on
    return 0;
  }
  return sum < 0 ? -limit : limit;
}

VERGENCE_FW_HOT std::int16_t Axis::tick(std::uint16_t raw_counts, std::uint32_t gpio, std::size_t i,
                                        const TickConditions& c) {
  // Encoder: the signed 16-bit difference unwraps the hardware counter (valid while the axis
  // moves less than 32768 counts per tick).
  std::int32_t delta =
      static_cast<std::int16_t>(static_cast<std::uint16_t>(raw_counts - last_raw_));
  last_raw_ = raw_counts;
  delta *= t_.direction;  // ±1 (derive_tuning): one MUL, no compare and conditional negate
  delta_counts_ = delta;
  position_counts_ += delta;
  // Tracking observer (PLL): predict, then correct by the measured position.
  pos_est_q16_ += vel_est_q16_;
  const std::int32_t err = saturate_i32(position_counts_ * kQ16One - pos_est_q16_);
  pos_est_q16_ += t_.observer_kp.apply(err);
  vel_est_q16_ = saturate_i32(std::int64_t{vel_est_q16_} + t_.observer_ki.apply(err));

  // An axis that is not fitted stays disabled (reset() puts it there, apply_request() takes
  // no request for it, raise_alarms() skips it) and its encoder-jump limit is one no 16-bit
  // difference exceeds (derive_tuning), so it runs this path without a test of its own and
  // never drives or faults.
  // |delta| > jump as one unsigned compare: delta + jump wraps to above 2·jump exactly when
  // delta < -jump (delta is a 16-bit difference; jump >= 0, 1..30000 by the parameter table).
  const auto jump = static_cast<std::uint32_t>(t_.encoder_jump_counts);
  if (static_cast<std::uint32_t>(delta) + jump > 2u * jump) raise(fault::encoder_jump);
  // The e-stop and the heartbeat were raised by the controller before this tick
  // (raise_alarms). A relaxed look at the mail: take_mail() synchronises with the main loop,
  // so the barrier is paid only when there is mail. The tick's own reminder of a waiting
  // motion costs a compare until that motion's start tick.
  if (const std::uint32_t mail = mail_.load(std::memory_order_relaxed); mail != 0) [[unlikely]] {
    if (mail != kMailWaiting) {
      take_mail(c);
    } else if (c.tick == waiting_start_tick_) {
      start_waiting(c);
    }
  }

  std::int32_t out_q31 = 0;
  const bool position_loop = t_.kind == AxisKind::position;
  if (state_ == DriveState::operating) [[likely]] {
    runner_.step();
    // c.limit_switches: every axis' switches, one test (almost always open); then this
    // axis' switches and the direction.
    if (c.limit_switches != 0) [[unlikely]] {
      const std::int64_t v = runner_.velocity_q32();
      if (((gpio & gpio_in::limit_positive(i)) && v > 0) ||
          ((gpio & gpio_in::limit_negative(i)) && v < 0)) {
        raise(fault::limit_switch);  // controlled stop: keep the loop closed while braking
      }
    }
    out_q31 = control(position_loop);
  } else {
    switch (state_) {
      case DriveState::operating:  // taken above, not reached
        break;
      case DriveState::disabled:
      case DriveState::ready:
      case DriveState::fault:
        hold_here();
        integrator_q31_ = 0;
        effort_ticks_ = 0;
        break;
      case DriveState::homing:
        runner_.step();
        homing_step(gpio, i);
        if (state_ == DriveState::homing) out_q31 = control(true);
        break;
      case DriveState::quick_stop:
      case DriveState::fault_reaction:
        runner_.step();
        if (runner_.at_rest()) {
          if (state_ == DriveState::fault_reaction) {
            enter_fault();
            break;
          }
        } else if (++stop_ticks_ > t_.stop_timeout_margin_ticks) {
          raise(fault::stop_timeout);
          break;
        }
        out_q31 = control(position_loop);
        break;
    }
  }
  // Only the driving states compute an output, and control() returns 0 when it latches a
  // fault, so no tick ends with a nonzero output and the bridge off.
  // |out_q31| <= effort limit <= kEffortLimitMaxQ31, so the duty is within full scale.
  const std::int32_t duty = round_shift16(out_q31);
  duty_q15_ = static_cast<std::int16_t>(duty);
  return static_cast<std::int16_t>(duty * t_.direction);
}

}  // namespace vergence::fw
