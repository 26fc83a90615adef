// The plant channel of the processor-in-the-loop (PIL) variant, head-controller-pil: QEMU's
// STM32F405 has no encoder or advanced timers, so the plant runs on the host and this ServoIo
// exchanges one frame per servo tick with it over USART2, in lockstep: the host's frame carries
// the encoder counts and input levels of tick k, its arrival runs tick k, and the reply carries
// the duties and output levels. Time is the tick count: the image's clock advances by one tick
// period per plant frame, so the run is deterministic under -icount.
//
// Only the PIL image links this file; the production image reads the timers directly and has
// no trace of the channel in its tick.
//
//   host -> board  0xA5 | seq u8 | 6 x encoder count u16 | gpio_in u32  | sum u8   (19 bytes)
//   board -> host  0x5A | seq u8 | 6 x duty i16          | gpio_out u32 | sum u8   (19 bytes)
//   little-endian; sum = (sum of the bytes between the sync byte and the sum) mod 256.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "vergence/board/board_hal.hpp"
#include "vergence/fw/hal.hpp"

namespace vergence::board::pil {

inline constexpr std::uint8_t kToBoardSync = 0xA5;
inline constexpr std::uint8_t kToHostSync = 0x5A;
inline constexpr std::size_t kFrameBytes = 19;

/// Parses host->board frames byte by byte; resynchronises on the next sync byte after an error.
class FrameParser {
 public:
  /// True when `byte` completed a valid frame (then inputs() holds it).
  bool push(std::uint8_t byte);
  [[nodiscard]] const fw::ServoInputs& inputs() const { return inputs_; }
  [[nodiscard]] std::uint8_t seq() const { return seq_; }
  [[nodiscard]] std::uint32_t bad_frames() const { return bad_frames_; }

 private:
  std::array<std::uint8_t, kFrameBytes> buf_{};
  std::size_t fill_ = 0;
  fw::ServoInputs inputs_{};
  std::uint8_t seq_ = 0;
  std::uint32_t bad_frames_ = 0;
};

/// Encodes the board->host reply.
std::array<std::uint8_t, kFrameBytes> encode_reply(std::uint8_t seq, const fw::ServoOutputs& out);

class PilServoIo final : public fw::ServoIo {
 public:
  using Tick = void (*)();
  PilServoIo(TickClock& clock, Tick tick) : clock_(clock), tick_(tick) {}
  /// USART2 at its pins, its interrupt at the servo priority.
  void start(std::uint32_t apb1_hz);

  void read_servo_inputs(fw::ServoInputs& in) override;
  void write_servo_outputs(const fw::ServoOutputs& out) override;

  /// USART2_IRQHandler: a complete frame runs one servo tick and sends the reply.
  void on_irq();

 private:
  TickClock& clock_;
  Tick tick_;
  FrameParser parser_;
  fw::ServoOutputs outputs_{};
};

}  // namespace vergence::board::pil
