// The firmware core's HAL (vergence/fw/hal.hpp) on this board: the servo I/O on the encoder
// timers, software quadrature, PWM timers and GPIO; the clock from the servo tick; headlink
// through Link; the parameter sector through the flash driver.
#pragma once

#include <array>
#include <cstdint>

#include "vergence/board/flash_layout.hpp"
#include "vergence/board/link.hpp"
#include "vergence/board/quadrature.hpp"
#include "vergence/board/timers.hpp"
#include "vergence/fw/hal.hpp"

namespace vergence::board {

/// Time base of the image: servo ticks counted by the tick interrupt, refined by SysTick's
/// counter in production (the PIL variant has no SysTick: its ticks come from the plant).
class TickClock final : public fw::Clock {
 public:
  explicit TickClock(std::uint32_t tick_period_us) : tick_period_us_(tick_period_us) {}
  /// The tick interrupt, before the core's tick.
  void advance() { ticks_ = ticks_ + 1; }
  [[nodiscard]] std::uint64_t now_us() const override;
  [[nodiscard]] std::uint64_t ticks() const;
  /// ticks() for the interrupt that advances the clock: nothing else writes it, so the two
  /// loads need no critical section there.
  [[nodiscard]] std::uint64_t ticks_in_tick() const { return ticks_; }
  [[nodiscard]] std::uint32_t tick_period_us() const { return tick_period_us_; }

 private:
  std::uint32_t tick_period_us_;
  volatile std::uint64_t ticks_ = 0;
};

/// Encoders, limit/index/e-stop inputs, camera trigger, PWM, directions and enables.
class HardwareServoIo final : public fw::ServoIo {
 public:
  explicit HardwareServoIo(const TickClock& clock) : clock_(clock) {}
  /// Clocks, pins and timers; every output starts off.
  void start(std::uint32_t apb1_timer_hz, std::uint32_t apb2_timer_hz);

  void read_servo_inputs(fw::ServoInputs& in) override;
  void write_servo_outputs(const fw::ServoOutputs& out) override;

  // Edge interrupts (EXTI0..3: soft encoders, EXTI9_5: the camera trigger).
  void on_soft_encoder_edge(unsigned axis_offset);  // 0 = steering, 1 = drive
  void on_camera_trigger();

  [[nodiscard]] std::uint32_t missed_encoder_edges() const {
    return soft_[0].missed_edges() + soft_[1].missed_edges();
  }

 private:
  const TickClock& clock_;
  std::array<EncoderTimer, 4> encoders_{EncoderTimer{reg::kTim2}, EncoderTimer{reg::kTim3},
                                        EncoderTimer{reg::kTim4}, EncoderTimer{reg::kTim5}};
  std::array<SoftQuadrature, 2> soft_{};
  AdvancedPwm pwm1_{reg::kTim1};
  AdvancedPwm pwm8_{reg::kTim8};
  volatile std::uint32_t trigger_edges_ = 0;
  volatile std::uint64_t trigger_us_ = 0;
};

/// headlink messages between Link and the core's dispatcher, framing-agnostic.
class LinkTransport final : public fw::Transport {
 public:
  explicit LinkTransport(Link& link) : link_(link) {}
  bool receive(fw::ReceivedMessage& out) override;
  bool send(std::uint16_t message_id, std::span<const std::uint8_t> payload) override;

 private:
  Link& link_;
};

/// Parameter sector A (layout::kParamsABase, 16 KiB).
class ParamSector final : public fw::ParamFlash {
 public:
  [[nodiscard]] std::size_t size_bytes() const override { return layout::kParamsBytes; }
  bool read(std::size_t offset, std::span<std::uint8_t> out) override;
  bool erase() override;
  bool write(std::size_t offset, std::span<const std::uint8_t> data) override;
};

}  // namespace vergence::board
