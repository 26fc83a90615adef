// The bootloader's side of headlink, apart from any transport: what the bootloader answers to
// each message it receives, and when it sends its periodic NodeStatus. The STM32F405
// bootloader (firmware/boot/src/main.cpp) and the HIL emulator's bootloader
// (hil/emulator/src/bootloader_firmware.cpp) both run this code, so the host's updater is tested
// against the very logic that runs on the board.
//
// Served: Hello (answered with the bootloader's Hello), BootEnter (acknowledged: already here),
// BootErase, BootWrite, BootVerify, BootJump (Updater). Any other message is ignored, as the
// application's commands mean nothing here. A boot_* message that does not decode is answered
// with an Ack carrying decode_error. After a successful BootJump the caller resets once the
// BootAck has gone out (reset_pending()).
#pragma once

#include <cstdint>
#include <span>

#include "headlink/messages.hpp"
#include "vergence/boot/updater.hpp"

namespace vergence::boot {

/// Where the server's replies go (a transport of the board or of the emulator).
class ReplySink {
 public:
  virtual void send(const headlink::Hello& m) = 0;
  virtual void send(const headlink::BootAck& m) = 0;
  virtual void send(const headlink::Ack& m) = 0;
  virtual void send(const headlink::NodeStatus& m) = 0;

 protected:
  ~ReplySink() = default;
};

class Server {
 public:
  /// Delay between the BootAck of a successful BootJump and the reset (the ack must leave).
  static constexpr std::uint64_t kJumpDelayUs = 20'000;

  Server(Updater& updater, const headlink::Hello& hello, ReplySink& sink)
      : updater_(updater), hello_(hello), sink_(sink) {}

  /// Sends the bootloader's Hello (at start-up) and checks the slot for the status reports.
  void begin(std::uint64_t now_us);
  /// One received message.
  void handle(std::uint8_t message_id, std::span<const std::uint8_t> payload, std::uint64_t now_us);
  /// Periodic work: the NodeStatus every kNodeStatusPeriodUs.
  void poll(std::uint64_t now_us);

  /// True once a BootJump was accepted and its delay has passed: reset now (the reset's
  /// check of the slot starts the application).
  [[nodiscard]] bool reset_due(std::uint64_t now_us) const {
    return reset_at_us_ != 0 && now_us >= reset_at_us_;
  }
  [[nodiscard]] const headlink::Hello& hello() const { return hello_; }

 private:
  Updater& updater_;
  headlink::Hello hello_;
  ReplySink& sink_;
  bool slot_valid_ = false;
  std::uint64_t next_status_us_ = 0;
  std::uint16_t status_seq_ = 0;
  std::uint64_t reset_at_us_ = 0;  // 0: none pending
};

}  // namespace vergence::boot
