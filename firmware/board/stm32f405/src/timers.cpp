#include "vergence/board/timers.hpp"

namespace vergence::board {

void EncoderTimer::start(std::uint8_t filter) {
  using namespace reg::tim_bits;
  auto& t = reg::tim(base_);
  t.CR1 = 0;
  t.SMCR = kSmcrEncoderMode3;
  const std::uint32_t f = std::uint32_t{filter & 0xFu} << 4;
  t.CCMR1 = (kCcmrInputTi | f) | ((kCcmrInputTi | f) << 8);  // IC1 on TI1, IC2 on TI2
  t.CCER = 0;                                                // both non-inverted
  t.PSC = 0;
  t.ARR = 0xFFFFu;
  t.CNT = 0;
  t.EGR = kEgrUg;
  t.CR1 = kCr1Cen;
}

bool AdvancedPwm::start(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz) {
  using namespace reg::tim_bits;
  if (pwm_hz == 0) return false;
  const std::uint32_t ticks = timer_clock_hz / pwm_hz;
  if (ticks < 2 || ticks > 0x1'0000u) return false;
  auto& t = reg::tim(base_);
  t.CR1 = 0;
  t.BDTR = 0;  // MOE off while configuring
  t.PSC = 0;
  t.ARR = ticks - 1;
  period_ = ticks;  // compare == period means 100 % duty in PWM mode 1
  for (auto& ccr : t.CCR)
    ccr = 0;
  const std::uint32_t pwm = kCcmrPwm1 | kCcmrPreload;
  t.CCMR1 = pwm | (pwm << 8);
  t.CCMR2 = pwm | (pwm << 8);
  t.CCER = (1u << 0) | (1u << 4) | (1u << 8) | (1u << 12);  // CC1E..CC4E, active high
  t.RCR = 0;
  t.EGR = kEgrUg;
  t.CR1 = kCr1Arpe | kCr1Cen;
  return true;
}

void AdvancedPwm::enable_outputs(bool on) {
  if (on) {
    reg::set_bits(reg::tim(base_).BDTR, reg::tim_bits::kBdtrMoe);
  } else {
    reg::clear_bits(reg::tim(base_).BDTR, reg::tim_bits::kBdtrMoe);
  }
}

}  // namespace vergence::board
