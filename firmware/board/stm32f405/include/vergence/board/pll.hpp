// Clock-tree arithmetic for the STM32F405 main PLL (RM0090 §6.3.2), kept free of registers so
// that it is checked on the host: f_vco = f_in * N / M, SYSCLK = f_vco / P, USB = f_vco / Q.
#pragma once

#include <cstdint>
#include <optional>

namespace vergence::board {

struct PllConfig {
  std::uint32_t m = 0;  ///< 2..63, chosen so that f_in / M = 1 MHz (RM0090 recommends 2 MHz max)
  std::uint32_t n = 0;  ///< 50..432
  std::uint32_t p = 0;  ///< 2, 4, 6 or 8
  std::uint32_t q = 0;  ///< 2..15
  std::uint32_t sysclk_hz = 0;
  std::uint32_t usb_hz = 0;
};

/// Finds M, N, P, Q giving exactly `sysclk_hz` and a 48 MHz USB clock from `input_hz`, with the
/// VCO input at 1 MHz (low jitter) or 2 MHz and the VCO within 100..432 MHz. nullopt if none.
constexpr std::optional<PllConfig> solve_pll(std::uint32_t input_hz, std::uint32_t sysclk_hz) {
  constexpr std::uint32_t kUsbHz = 48'000'000;
  for (const std::uint32_t vco_in_hz : {1'000'000u, 2'000'000u}) {
    if (input_hz % vco_in_hz != 0) continue;
    const std::uint32_t m = input_hz / vco_in_hz;
    if (m < 2 || m > 63) continue;
    for (const std::uint32_t p : {2u, 4u, 6u, 8u}) {
      const std::uint64_t vco_hz = std::uint64_t{sysclk_hz} * p;
      if (vco_hz < 100'000'000u || vco_hz > 432'000'000u || vco_hz % vco_in_hz != 0) continue;
      const auto n = static_cast<std::uint32_t>(vco_hz / vco_in_hz);
      if (n < 50 || n > 432 || vco_hz % kUsbHz != 0) continue;
      const auto q = static_cast<std::uint32_t>(vco_hz / kUsbHz);
      if (q < 2 || q > 15) continue;
      return PllConfig{m, n, p, q, sysclk_hz, kUsbHz};
    }
  }
  return std::nullopt;
}

/// Flash wait states for HCLK at 2.7..3.6 V (RM0090 table 10): one per started 30 MHz.
constexpr std::uint32_t flash_wait_states(std::uint32_t hclk_hz) {
  return hclk_hz == 0 ? 0 : (hclk_hz - 1) / 30'000'000u;
}

/// PLLCFGR value for a solved configuration (P is encoded as P/2 - 1).
constexpr std::uint32_t pllcfgr_value(const PllConfig& c, bool source_hse) {
  return c.m | (c.n << 6) | (((c.p / 2) - 1) << 16) | (source_hse ? (1u << 22) : 0u) | (c.q << 24);
}

}  // namespace vergence::board
