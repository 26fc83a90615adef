// Internal flash programming (RM0090 §3.6): sector erase and 32-bit word programming, every
// wait bounded. The STM32F405 has one bank: while the flash is busy the CPU stalls on any fetch
// from flash, interrupts included, so a sector erase (up to 2 s for 128 KiB) stops the servo
// loop. The core only writes parameters with the axes disabled; the bootloader does not servo.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace vergence::board {

enum class FlashResult : std::uint8_t {
  ok,
  out_of_range,     ///< address not in flash, or the range crosses its end
  misaligned,       ///< program address not word aligned
  busy_timeout,     ///< BSY did not clear in time
  write_protected,  ///< WRPERR
  program_error,    ///< PGAERR/PGPERR/PGSERR: alignment, parallelism or sequence
  operation_error,  ///< OPERR
  verify_failed,    ///< read back differs from what was written
  locked,           ///< the unlock sequence was refused
};

constexpr std::string_view to_string(FlashResult r) {
  switch (r) {
    case FlashResult::ok:
      return "ok";
    case FlashResult::out_of_range:
      return "address outside flash";
    case FlashResult::misaligned:
      return "address not word aligned";
    case FlashResult::busy_timeout:
      return "flash busy timeout";
    case FlashResult::write_protected:
      return "sector write protected";
    case FlashResult::program_error:
      return "program sequence error";
    case FlashResult::operation_error:
      return "flash operation error";
    case FlashResult::verify_failed:
      return "read-back mismatch";
    case FlashResult::locked:
      return "flash controller locked";
  }
  return "invalid flash result";
}

/// Erases the sector that starts at `sector_base` (exactly a sector start, layout::kSectors).
FlashResult flash_erase_sector(std::uint32_t sector_base);

/// Programs `data` at `address` (word aligned), 32 bits at a time; a short last word is padded
/// with 0xFF (erased). The target must be erased. Reads back and compares.
FlashResult flash_program(std::uint32_t address, std::span<const std::uint8_t> data);

}  // namespace vergence::board
