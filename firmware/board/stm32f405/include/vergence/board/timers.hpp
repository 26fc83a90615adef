// Encoder inputs on timers in encoder mode and PWM outputs on the advanced timers.
#pragma once

#include <cstdint>

#include "vergence/board/regs.hpp"

namespace vergence::board {

/// A timer in encoder mode 3 (RM0090 §18.3.12: counts on both edges of TI1 and TI2, x4).
/// The counter wraps at 16 bits on every timer (ARR = 0xFFFF also on the 32-bit TIM2/TIM5), which
/// is what the core expects: it extends the raw counts itself.
class EncoderTimer {
 public:
  explicit constexpr EncoderTimer(std::uintptr_t base) : base_(base) {}

  /// Configures the timer (its clock and pins must be on) with an input filter of
  /// `filter` (0..15, RM0090 ICxF) on both channels, and starts it at 0.
  void start(std::uint8_t filter = 3);

  [[nodiscard]] std::uint16_t count() const {
    return static_cast<std::uint16_t>(reg::tim(base_).CNT);
  }

 private:
  std::uintptr_t base_;
};

/// TIM1 or TIM8 as four edge-aligned PWM outputs (mode 1, preloaded), main output gated by MOE.
class AdvancedPwm {
 public:
  explicit constexpr AdvancedPwm(std::uintptr_t base) : base_(base) {}

  /// Starts the counter at `pwm_hz` from `timer_clock_hz` with all compares at 0 and the main
  /// outputs off. Returns false if the period does not fit 16 bits.
  bool start(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz);

  /// Compare value for `channel` (0..3), clamped to the period.
  void set_compare(unsigned channel, std::uint32_t compare) {
    reg::tim(base_).CCR[channel & 3u] = compare > period_ ? period_ : compare;
  }
  /// Main output enable (BDTR.MOE). Off drives every output to its idle (low) level.
  void enable_outputs(bool on);
  [[nodiscard]] std::uint32_t period() const { return period_; }

 private:
  std::uintptr_t base_;
  std::uint32_t period_ = 0;
};

}  // namespace vergence::board
