// Clock tree: 8 MHz crystal (HSE) -> PLL -> 168 MHz SYSCLK/HCLK, APB1 42 MHz (timers 84 MHz),
// APB2 84 MHz (timers 168 MHz), 48 MHz for USB. Every wait on a ready bit is bounded, so the
// start-up never hangs: on a dead crystal the PLL runs from the 16 MHz HSI instead, and where
// the RCC is not there at all (QEMU reads it as zeros) the emulator's fixed 168 MHz is assumed.
#pragma once

#include <cstdint>

namespace vergence::board {

struct ClockConfig {
  std::uint32_t hse_hz = 8'000'000;       ///< crystal on the board
  std::uint32_t sysclk_hz = 168'000'000;  ///< target SYSCLK = HCLK
  /// Polls of a ready bit before giving up. HSE start-up is specified at 2 ms max; at the
  /// 16 MHz reset clock one poll is ~6 cycles, so 100k polls is ~40 ms of margin.
  std::uint32_t ready_polls = 100'000;
};

enum class ClockSource : std::uint8_t {
  pll_from_hse,  ///< normal operation
  pll_from_hsi,  ///< crystal did not start; 1 % HSI accuracy (CAN timing is then marginal)
  hsi,           ///< PLL did not lock: 16 MHz, USB unusable
  emulated,      ///< RCC reads as all zeros (QEMU): the emulator runs the core at 168 MHz
};

struct ClockStatus {
  ClockSource source = ClockSource::hsi;
  std::uint32_t sysclk_hz = 16'000'000;
  std::uint32_t apb1_hz = 16'000'000;
  std::uint32_t apb2_hz = 16'000'000;
  bool hse_timeout = false;
  bool pll_timeout = false;
  bool switch_timeout = false;
  [[nodiscard]] bool usb_clock_ok() const {
    return source == ClockSource::pll_from_hse || source == ClockSource::pll_from_hsi;
  }
};

/// Brings up the clock tree (see the file comment). Call once, first thing in main.
ClockStatus configure_clocks(const ClockConfig& config = {});

/// The status that configure_clocks() returned (for status reports and the drivers).
const ClockStatus& clock_status();

}  // namespace vergence::board
