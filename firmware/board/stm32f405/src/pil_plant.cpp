#include "vergence/board/pil_plant.hpp"

#include "vergence/board/gpio.hpp"
#include "vergence/board/irq.hpp"
#include "vergence/board/pins.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board::pil {

bool FrameParser::push(std::uint8_t byte) {
  if (fill_ == 0 && byte != kToBoardSync) return false;
  buf_[fill_++] = byte;
  if (fill_ < kFrameBytes) return false;
  fill_ = 0;
  std::uint8_t sum = 0;
  for (std::size_t i = 1; i + 1 < kFrameBytes; ++i)
    sum = static_cast<std::uint8_t>(sum + buf_[i]);
  if (sum != buf_[kFrameBytes - 1]) {
    ++bad_frames_;
    return false;
  }
  seq_ = buf_[1];
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    inputs_.encoder_counts[i] =
        static_cast<std::uint16_t>(buf_[2 + 2 * i] | (buf_[3 + 2 * i] << 8));
  }
  inputs_.gpio_in = std::uint32_t{buf_[14]} | (std::uint32_t{buf_[15]} << 8) |
                    (std::uint32_t{buf_[16]} << 16) | (std::uint32_t{buf_[17]} << 24);
  return true;
}

std::array<std::uint8_t, kFrameBytes> encode_reply(std::uint8_t seq, const fw::ServoOutputs& out) {
  std::array<std::uint8_t, kFrameBytes> f{};
  f[0] = kToHostSync;
  f[1] = seq;
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    const auto d = static_cast<std::uint16_t>(out.pwm_duty[i]);
    f[2 + 2 * i] = static_cast<std::uint8_t>(d);
    f[3 + 2 * i] = static_cast<std::uint8_t>(d >> 8);
  }
  for (std::size_t i = 0; i < 4; ++i)
    f[14 + i] = static_cast<std::uint8_t>(out.gpio_out >> (8 * i));
  std::uint8_t sum = 0;
  for (std::size_t i = 1; i + 1 < kFrameBytes; ++i)
    sum = static_cast<std::uint8_t>(sum + f[i]);
  f[kFrameBytes - 1] = sum;
  return f;
}

void PilServoIo::start(std::uint32_t apb1_hz) {
  reg::set_bits(reg::rcc().APB1ENR, reg::rcc_bits::kApb1Usart2);
  gpio_enable_clock(Port::a);
  gpio_alternate(pins::kUsart2Tx, 7);
  gpio_alternate(pins::kUsart2Rx, 7, Speed::very_high, Pull::up);
  auto& u = reg::usart(reg::kUsart2);
  u.BRR = apb1_hz / 1'000'000u;
  u.CR1 = reg::usart_bits::kCr1Ue | reg::usart_bits::kCr1Te | reg::usart_bits::kCr1Re |
          reg::usart_bits::kCr1Rxneie;
  irq_enable(Irq::usart2, priority::kPlantLink);
}

void PilServoIo::read_servo_inputs(fw::ServoInputs& in) {
  // Called by the tick in on_irq(), right after the clock advanced. The plant sends no
  // camera trigger: those fields keep what they hold.
  const fw::ServoInputs& frame = parser_.inputs();
  in.encoder_counts = frame.encoder_counts;
  in.gpio_in = frame.gpio_in;
  in.now_us = clock_.ticks_in_tick() * clock_.tick_period_us();
}

void PilServoIo::write_servo_outputs(const fw::ServoOutputs& out) {
  outputs_ = out;
}

void PilServoIo::on_irq() {
  auto& u = reg::usart(reg::kUsart2);
  for (;;) {
    const std::uint32_t sr = u.SR;
    if ((sr & reg::usart_bits::kSrRxne) == 0) {
      // An overrun (or any flag that raised the interrupt without data) is cleared by the
      // SR-then-DR read; otherwise the interrupt would fire again at once, forever.
      if ((sr & reg::usart_bits::kSrOre) != 0) (void)u.DR;
      break;
    }
    if (!parser_.push(static_cast<std::uint8_t>(u.DR))) continue;
    clock_.advance();
    tick_();
    const auto reply = encode_reply(parser_.seq(), outputs_);
    for (const std::uint8_t b : reply) {
      // QEMU's USART sends synchronously (TXE is always set); bounded all the same.
      for (std::uint32_t i = 0; i < 100'000u && (u.SR & reg::usart_bits::kSrTxe) == 0; ++i) {
      }
      u.DR = b;
    }
  }
}

}  // namespace vergence::board::pil
