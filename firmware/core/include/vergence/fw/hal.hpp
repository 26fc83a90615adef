// The hardware abstraction the firmware core sees: everything it needs from a board, and
// nothing more. The STM32F405 board (firmware/board/stm32f405) and the HIL emulator
// (hil/emulator) each implement these four interfaces; tests implement them with fakes.
//
// Calling contexts:
//   * ServoIo is used only from the servo tick (an interrupt on the board, 10 kHz by default).
//     Both calls must be constant-time and must not block.
//   * Clock, Transport and ParamFlash are used only from the main loop (Controller::poll()).
//
// Freestanding: no heap, no exceptions. The interfaces have protected non-virtual destructors,
// so nothing ever deletes through them (no operator delete is referenced).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace vergence::fw {

/// The six axes served by one controller. The numbering is the index into every per-axis array.
enum class AxisId : std::uint8_t {
  pan = 0,             ///< head pan, positive to the left
  elevation = 1,       ///< head elevation, positive up
  vergence_left = 2,   ///< left eye vergence, positive inwards
  vergence_right = 3,  ///< right eye vergence, positive inwards
  steering = 4,        ///< base steering angle (position axis), positive left
  drive = 5,           ///< base drive wheel (velocity axis), positive forward
};
inline constexpr std::size_t kAxisCount = 6;

constexpr std::size_t axis_index(AxisId axis) {
  return static_cast<std::size_t>(axis);
}

/// Bits of ServoInputs::gpio_in. Each level is "active" = 1, whatever the wiring polarity (the
/// board inverts active-low lines).
namespace gpio_in {
/// Negative-end limit switch of axis i (i = axis index).
constexpr std::uint32_t limit_negative(std::size_t i) {
  return 1u << (i);
}
/// Positive-end limit switch of axis i.
constexpr std::uint32_t limit_positive(std::size_t i) {
  return 1u << (8 + i);
}
/// Encoder index (Z) pulse of axis i, as a level sampled at the tick.
constexpr std::uint32_t index_pulse(std::size_t i) {
  return 1u << (16 + i);
}
/// External emergency-stop input (e.g. a host GPIO line or a mushroom button).
inline constexpr std::uint32_t emergency_stop = 1u << 24;
}  // namespace gpio_in

/// Bits of ServoOutputs::gpio_out.
namespace gpio_out {
/// Power-stage enable of axis i (H-bridge enable). 0 = bridge off, the motor coasts.
constexpr std::uint32_t axis_enable(std::size_t i) {
  return 1u << (i);
}
/// Status LED: on while any axis is operating.
inline constexpr std::uint32_t status_led = 1u << 8;
/// Fault LED: on while any fault is latched.
inline constexpr std::uint32_t fault_led = 1u << 9;
}  // namespace gpio_out

/// Full-scale PWM duty: ServoOutputs::pwm_duty of +kPwmDutyFullScale is 100 % forward.
inline constexpr std::int16_t kPwmDutyFullScale = 32767;

/// Everything the servo tick reads, sampled once at the start of the tick.
struct ServoInputs {
  /// Microsecond timestamp of this sample (same clock as Clock::now_us).
  std::uint64_t now_us = 0;
  /// Raw 16-bit hardware encoder counters (timers in encoder mode); they wrap freely.
  std::array<std::uint16_t, kAxisCount> encoder_counts{};
  /// Input levels, see namespace gpio_in.
  std::uint32_t gpio_in = 0;
  /// Number of camera-trigger edges seen so far (the board's edge interrupt increments it;
  /// it wraps). A change since the last tick makes the core latch every axis position.
  std::uint32_t camera_trigger_edges = 0;
  /// Microsecond timestamp of the latest camera-trigger edge.
  std::uint64_t camera_trigger_time_us = 0;
};

/// Everything the servo tick writes, once at the end of the tick.
struct ServoOutputs {
  /// Signed PWM duty per axis, -kPwmDutyFullScale..+kPwmDutyFullScale. Positive duty drives
  /// the motor so that its encoder counts up.
  std::array<std::int16_t, kAxisCount> pwm_duty{};
  /// Output levels, see namespace gpio_out.
  std::uint32_t gpio_out = 0;
};

/// Monotonic microsecond clock (the same time base as ServoInputs::now_us).
class Clock {
 public:
  virtual std::uint64_t now_us() const = 0;

 protected:
  ~Clock() = default;
};

/// The servo tick's hardware: encoders, limit/index/trigger inputs, PWM and enables.
class ServoIo {
 public:
  /// Samples encoders and inputs. Called once at the start of every servo tick.
  virtual void read_servo_inputs(ServoInputs& in) = 0;
  /// Applies duties and output levels. Called once at the end of every servo tick.
  virtual void write_servo_outputs(const ServoOutputs& out) = 0;

 protected:
  ~ServoIo() = default;
};

/// One headlink message without framing: the board (CAN, USB, UART) or the emulator puts the
/// framing around it.
struct ReceivedMessage {
  std::uint16_t message_id = 0;
  /// Payload bytes, owned by the transport, valid until the next Transport::receive() call.
  std::span<const std::uint8_t> payload{};
  /// Node id of the sender (host = 0 by convention of the link layer).
  std::uint8_t source_node = 0;
  /// Microsecond timestamp of reception (Clock time base).
  std::uint64_t received_us = 0;
};

/// Message transport, framing-agnostic.
class Transport {
 public:
  /// Takes the next complete incoming message, if any. Non-blocking.
  virtual bool receive(ReceivedMessage& out) = 0;
  /// Queues one outgoing message. Returns false when the transmit queue is full (the message
  /// is dropped and the caller counts it); never blocks.
  virtual bool send(std::uint16_t message_id, std::span<const std::uint8_t> payload) = 0;

 protected:
  ~Transport() = default;
};

/// The parameter sector of flash. Erased bytes read 0xFF; writes only clear bits.
class ParamFlash {
 public:
  /// Size of the parameter sector in bytes.
  virtual std::size_t size_bytes() const = 0;
  /// Reads out.size() bytes at offset. Returns false if the range is outside the sector.
  virtual bool read(std::size_t offset, std::span<std::uint8_t> out) = 0;
  /// Erases the whole sector (all bytes 0xFF). May take tens of milliseconds on the MCU.
  virtual bool erase() = 0;
  /// Programs data at offset (which must be erased). Returns false on a range or program error.
  virtual bool write(std::size_t offset, std::span<const std::uint8_t> data) = 0;

 protected:
  ~ParamFlash() = default;
};

/// The whole HAL as the core takes it: four references, which may all be the same object.
struct Hal {
  Clock& clock;
  ServoIo& servo;
  Transport& transport;
  ParamFlash& flash;
};

}  // namespace vergence::fw
