#include "vergence/board/system.hpp"

#include "vergence/board/regs.hpp"

namespace vergence::board {

// The boot request lives in its own NOLOAD section at the start of SRAM (ld/*.ld).
[[gnu::section(".boot_request")]] volatile BootRequest g_boot_request;

ResetCause take_reset_cause() {
  using namespace reg::rcc_bits;
  const std::uint32_t csr = reg::rcc().CSR;
  reg::set_bits(reg::rcc().CSR, kCsrRmvf);
  if ((csr & kCsrIwdgRst) != 0) return ResetCause::independent_watchdog;
  if ((csr & kCsrWwdgRst) != 0) return ResetCause::window_watchdog;
  if ((csr & kCsrSftRst) != 0) return ResetCause::software;
  if ((csr & kCsrPorRst) != 0) return ResetCause::power_on;
  if ((csr & kCsrBorRst) != 0) return ResetCause::brown_out;
  if ((csr & kCsrPinRst) != 0) return ResetCause::pin;
  return ResetCause::unknown;
}

void system_reset() {
  asm volatile("dsb" ::: "memory");
  reg::scb().AIRCR = reg::scb_bits::kAircrVectKey | (reg::scb().AIRCR & (0x7u << 8)) |
                     reg::scb_bits::kAircrSysResetReq;
  asm volatile("dsb" ::: "memory");
  for (;;) {
  }
}

void reset_into_bootloader(BootReason reason) {
  outputs_safe_state();
  g_boot_request.magic = kBootRequestMagic;
  g_boot_request.magic_complement = ~kBootRequestMagic;
  g_boot_request.reason = static_cast<std::uint32_t>(reason);
  g_boot_request.reserved = 0;
  system_reset();
}

BootReason take_boot_request() {
  const bool valid = g_boot_request.magic == kBootRequestMagic &&
                     g_boot_request.magic_complement == ~kBootRequestMagic;
  const std::uint32_t reason = g_boot_request.reason;
  g_boot_request.magic = 0;
  g_boot_request.magic_complement = 0;
  g_boot_request.reason = 0;
  if (!valid) return BootReason::none;
  return reason == static_cast<std::uint32_t>(BootReason::update_requested)
             ? BootReason::update_requested
             : BootReason::none;
}

UniqueId unique_id() {
  const auto* uid = reinterpret_cast<const volatile std::uint32_t*>(reg::kUniqueIdAddress);
  return UniqueId{{uid[0], uid[1], uid[2]}};
}

}  // namespace vergence::board
