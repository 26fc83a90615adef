#include "vergence/board/systick.hpp"

#include "vergence/board/irq.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board {

bool systick_start(std::uint32_t core_hz, std::uint32_t tick_hz) {
  using namespace reg::systick_bits;
  if (tick_hz == 0) return false;
  const std::uint32_t reload = core_hz / tick_hz - 1u;
  if (reload == 0 || reload > 0x00FF'FFFFu) return false;
  auto& st = reg::systick();
  st.CSR = 0;
  st.RVR = reload;
  st.CVR = 0;
  set_systick_priority(priority::kServoTick);
  st.CSR = kClkCpu | kTickint | kEnable;
  return true;
}

void systick_stop() {
  reg::systick().CSR = 0;
}

std::uint32_t systick_reload() {
  return reg::systick().RVR;
}

std::uint32_t systick_elapsed_cycles() {
  const std::uint32_t reload = reg::systick().RVR;
  const std::uint32_t current = reg::systick().CVR;  // counts down from reload to 0
  return current > reload ? 0u : reload - current;
}

}  // namespace vergence::board
