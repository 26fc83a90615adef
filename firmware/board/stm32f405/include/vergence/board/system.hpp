// Reset, reset causes, the boot request that the application leaves for the bootloader, and
// the safe state that every fault path goes through.
#pragma once

#include <cstdint>

namespace vergence::board {

enum class ResetCause : std::uint8_t {
  power_on,
  pin,
  software,
  independent_watchdog,
  window_watchdog,
  brown_out,
  unknown,
};

/// Reads and clears the RCC reset flags (call once at start-up).
ResetCause take_reset_cause();

[[noreturn]] void system_reset();

/// Why the bootloader was entered on request (stored with the request).
enum class BootReason : std::uint32_t {
  none = 0,
  update_requested = 1,  ///< the host asked for the bootloader (headlink)
};

/// The 16-byte record at layout::kBootRequestAddress. Start-up code never initialises it, so it
/// survives a system reset; a power cycle leaves noise, which the magic and its complement
/// reject.
struct BootRequest {
  std::uint32_t magic;
  std::uint32_t magic_complement;
  std::uint32_t reason;
  std::uint32_t reserved;
};
inline constexpr std::uint32_t kBootRequestMagic = 0x544F'4F42u;  // "BOOT"

/// Application side: leave the request and reset into the bootloader.
[[noreturn]] void reset_into_bootloader(BootReason reason);
/// Bootloader side: returns the pending reason (none if there is no valid request) and clears it.
BootReason take_boot_request();

/// Drive every power stage off: PWM main outputs disabled (TIM1/TIM8 MOE), drivers' enable lines
/// low. Safe to call from any context, including fault handlers. Defined by the image's pin map.
void outputs_safe_state();

/// Unique device id (RM0090 §39.1), 96 bits.
struct UniqueId {
  std::uint32_t words[3];
};
UniqueId unique_id();

}  // namespace vergence::board
