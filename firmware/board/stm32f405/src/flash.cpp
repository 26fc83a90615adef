#include "vergence/board/flash.hpp"

#include "vergence/board/flash_layout.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board {
namespace {

namespace fb = reg::flash_bits;

// A 128 KiB sector erase is specified at 2 s typical, 4 s max (DS8626 table 40); each poll is
// at least a few cycles at 168 MHz, so 400M polls cover it with margin.
constexpr std::uint32_t kBusyPolls = 400'000'000;

FlashResult wait_idle() {
  auto& f = reg::flash_if();
  for (std::uint32_t i = 0; i < kBusyPolls; ++i) {
    if ((f.SR & fb::kSrBsy) == 0) {
      const std::uint32_t sr = f.SR;
      f.SR = fb::kSrErrors | fb::kSrEop;  // rc_w1
      if ((sr & fb::kSrWrperr) != 0) return FlashResult::write_protected;
      if ((sr & (fb::kSrPgaerr | fb::kSrPgperr | fb::kSrPgserr)) != 0) {
        return FlashResult::program_error;
      }
      if ((sr & fb::kSrOperr) != 0) return FlashResult::operation_error;
      return FlashResult::ok;
    }
  }
  return FlashResult::busy_timeout;
}

bool unlock() {
  auto& f = reg::flash_if();
  if ((f.CR & fb::kCrLock) != 0) {
    f.KEYR = fb::kKey1;
    f.KEYR = fb::kKey2;
  }
  return (f.CR & fb::kCrLock) == 0;
}

void lock() {
  reg::set_bits(reg::flash_if().CR, fb::kCrLock);
}

}  // namespace

FlashResult flash_erase_sector(std::uint32_t sector_base) {
  const auto sector = layout::sector_of(sector_base);
  if (!sector || sector->base != sector_base) return FlashResult::out_of_range;
  if (!unlock()) return FlashResult::locked;
  auto& f = reg::flash_if();
  FlashResult r = wait_idle();
  if (r == FlashResult::ok) {
    f.CR = fb::kCrPsizeX32 | fb::kCrSer | (std::uint32_t{sector->number} << fb::kCrSnbShift);
    reg::set_bits(f.CR, fb::kCrStrt);
    r = wait_idle();
    f.CR = 0;
  }
  // Flush the data cache: it may hold the old content of the sector (RM0090 §3.5.2).
  auto& acr = reg::flash_if().ACR;
  const std::uint32_t saved = acr;
  acr = saved & ~fb::kAcrDcen;
  acr = (saved & ~fb::kAcrDcen) | fb::kAcrDcrst;
  acr = saved;
  lock();
  if (r != FlashResult::ok) return r;
  const auto* p = reinterpret_cast<const volatile std::uint32_t*>(sector_base);
  for (std::uint32_t i = 0; i < sector->bytes / 4; ++i) {
    if (p[i] != 0xFFFF'FFFFu) return FlashResult::verify_failed;
  }
  return FlashResult::ok;
}

FlashResult flash_program(std::uint32_t address, std::span<const std::uint8_t> data) {
  if (address % 4 != 0) return FlashResult::misaligned;
  if (!layout::within(address, static_cast<std::uint32_t>(data.size()), layout::kFlashBase,
                      layout::kFlashBytes)) {
    return FlashResult::out_of_range;
  }
  if (!unlock()) return FlashResult::locked;
  auto& f = reg::flash_if();
  FlashResult r = wait_idle();
  for (std::size_t i = 0; r == FlashResult::ok && i < data.size(); i += 4) {
    std::uint32_t word = 0xFFFF'FFFFu;
    for (std::size_t k = 0; k < 4 && i + k < data.size(); ++k) {
      word &= ~(0xFFu << (8 * k));
      word |= std::uint32_t{data[i + k]} << (8 * k);
    }
    f.CR = fb::kCrPsizeX32 | fb::kCrPg;
    *reinterpret_cast<volatile std::uint32_t*>(address + i) = word;
    r = wait_idle();
    f.CR = 0;
    if (r == FlashResult::ok &&
        *reinterpret_cast<const volatile std::uint32_t*>(address + i) != word) {
      r = FlashResult::verify_failed;
    }
  }
  lock();
  return r;
}

}  // namespace vergence::board
