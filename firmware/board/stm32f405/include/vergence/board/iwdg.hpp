// The independent watchdog (IWDG, RM0090 §21): once started it resets the chip unless it is
// refreshed in time, and nothing but a reset stops it. The head controller starts it before
// its main loop and refreshes it from the main loop only while the servo tick is alive
// (main.cpp), so a hung main loop and a dead servo tick both end in a reset, which leaves the
// power stages off (their enable lines and the PWM main outputs are off at reset).
//
// The IWDG counts the LSI oscillator: 32 kHz nominal, 17..47 kHz over parts and temperature
// (DS8626 table 36), so the real timeout spans nominal · 32/47 .. nominal · 32/17. The
// timing arithmetic below is register-free and checked on the host.
//
// QEMU's netduinoplus2 does not model the IWDG (an unimplemented device: writes are ignored,
// reads give 0); the start-up waits on its status bits are bounded, so the PIL image runs.
#pragma once

#include <cstdint>

namespace vergence::board {

inline constexpr std::uint32_t kLsiNominalHz = 32'000;
inline constexpr std::uint32_t kLsiMinHz = 17'000;
inline constexpr std::uint32_t kLsiMaxHz = 47'000;

struct IwdgTiming {
  std::uint32_t prescaler_code = 0;  ///< IWDG_PR: 0 → /4 … 6 → /256
  std::uint32_t reload = 0;          ///< IWDG_RLR, 1..4095 (the counter counts reload → 0)
};

/// The smallest prescaler whose 12-bit reload reaches `timeout_ms` at the nominal LSI, and the
/// reload for it; reload 0 if the timeout is out of the IWDG's reach (over 32.76 s).
constexpr IwdgTiming iwdg_timing(std::uint32_t timeout_ms) {
  for (std::uint32_t code = 0; code <= 6; ++code) {
    const std::uint64_t divider = 4u << code;
    // Counter ticks in timeout_ms at the nominal LSI, rounded.
    const std::uint64_t ticks =
        (std::uint64_t{timeout_ms} * kLsiNominalHz + divider * 500u) / (divider * 1000u);
    if (ticks >= 1 && ticks <= 4095) return {code, static_cast<std::uint32_t>(ticks)};
  }
  return {};
}

/// Timeout in ms for a timing at a given LSI frequency (for the bounds in the docs and tests).
constexpr std::uint32_t iwdg_timeout_ms(const IwdgTiming& t, std::uint32_t lsi_hz) {
  return static_cast<std::uint32_t>(std::uint64_t{t.reload} * (4u << t.prescaler_code) * 1000u /
                                    lsi_hz);
}

/// Starts the IWDG with `timing` (RM0090 §21.3: start, unlock, prescaler and reload, wait for
/// the updates, reload). Each wait is bounded; false if an update did not complete (the
/// watchdog then runs with whatever the hardware took, at worst the reset value 512 ms).
bool iwdg_start(const IwdgTiming& timing);
/// Reloads the counter (the "kick").
void iwdg_refresh();

}  // namespace vergence::board
