// The bootloader's logic, apart from any hardware: the image check that precedes every jump and
// the update protocol (headlink BootErase, BootWrite, BootVerify, BootJump, each answered by a
// BootAck). It sees flash only through FlashDevice, so the tests run it against a simulated
// flash and cut its power anywhere.
//
// Power-loss safety: the slot is valid only while its header record is intact, and the header
// is written last. BootErase erases the header's sector first; BootWrite programs the payload
// and keeps the header area in RAM; BootVerify checks everything, then programs the header and
// checks the slot again as the jump would. A power loss at any point before the header is
// complete leaves a slot that fails the check, so the controller stays in the bootloader.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/image.hpp"
#include "headlink/messages.hpp"

namespace vergence::boot {

/// Flash as the updater needs it. Addresses are absolute; read() is a view of memory-mapped
/// flash (or of the simulation's array).
class FlashDevice {
 public:
  /// Erases the sector starting at `sector_base`.
  virtual bool erase_sector(std::uint32_t sector_base) = 0;
  /// Programs erased flash; `address` and data.size() are multiples of 4.
  virtual bool program(std::uint32_t address, std::span<const std::uint8_t> data) = 0;
  /// The bytes at [address, address + bytes). Empty span if outside the device.
  virtual std::span<const std::uint8_t> read(std::uint32_t address, std::size_t bytes) const = 0;

 protected:
  ~FlashDevice() = default;
};

struct SectorSpan {
  std::uint32_t base = 0;
  std::uint32_t bytes = 0;
};

struct UpdaterConfig {
  headlink::image::Slot slot{};
  /// Sectors covering the slot, in address order, the first holding the header area.
  std::span<const SectorSpan> sectors{};
  /// Where the application's initial stack pointer may point (RAM).
  std::uint32_t ram_base = 0;
  std::uint32_t ram_bytes = 0;
};

/// Result of checking the application slot.
struct SlotCheck {
  headlink::image::Check check = headlink::image::Check::bad_magic;
  headlink::image::Header header{};
  std::uint32_t initial_sp = 0;
  std::uint32_t reset_vector = 0;
  [[nodiscard]] bool valid() const { return check == headlink::image::Check::ok; }
};

class Updater {
 public:
  Updater(FlashDevice& flash, const UpdaterConfig& config) : flash_(flash), config_(config) {}

  /// The full check of the slot: header record, board, address, size, CRC-32, SHA-256 and the
  /// vector table (initial SP in RAM, reset vector in the image, Thumb bit set).
  [[nodiscard]] SlotCheck check_slot() const;

  headlink::BootAck erase(const headlink::BootErase& m);
  headlink::BootAck write(const headlink::BootWrite& m);
  headlink::BootAck verify(const headlink::BootVerify& m);
  /// ok only when the slot checks valid now; the caller then jumps (after sending the ack).
  headlink::BootAck jump(const headlink::BootJump& m);

  /// Bytes written so far in the current session (the next expected BootWrite offset).
  [[nodiscard]] std::uint32_t next_offset() const { return next_offset_; }

 private:
  enum class State : std::uint8_t { idle, erased, verified };

  headlink::BootAck ack(std::uint16_t tag, headlink::MessageId request, headlink::BootError error,
                        std::uint32_t detail = 0) const;
  [[nodiscard]] std::uint32_t capacity() const;
  [[nodiscard]] headlink::image::Target target() const {
    return {config_.slot, config_.ram_base, config_.ram_bytes};
  }

  FlashDevice& flash_;
  UpdaterConfig config_;
  State state_ = State::idle;
  std::uint32_t image_bytes_ = 0;  ///< session's image size, header area included
  std::uint32_t next_offset_ = 0;
  std::array<std::uint8_t, headlink::image::kHeaderAreaBytes> header_area_{};
};

}  // namespace vergence::boot
