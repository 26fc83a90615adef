// SysTick as the servo tick. QEMU 7.2 clocks TIM2..TIM5 wrongly (see the mcu-qemu notes), and
// SysTick is the one periodic source that is right both there and on silicon.
#pragma once

#include <cstdint>

namespace vergence::board {

/// Starts SysTick from the core clock at `tick_hz` with its interrupt at the servo priority.
/// Returns false (and leaves SysTick off) when the reload does not fit its 24 bits.
bool systick_start(std::uint32_t core_hz, std::uint32_t tick_hz);
void systick_stop();

/// Core-clock cycles since the current tick began (0..reload), for sub-tick time stamps.
std::uint32_t systick_elapsed_cycles();
std::uint32_t systick_reload();

}  // namespace vergence::board
