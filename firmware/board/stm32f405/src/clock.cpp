#include "vergence/board/clock.hpp"

#include "vergence/board/pll.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board {
namespace {

ClockStatus g_status;

template <typename Pred>
bool poll_until(Pred done, std::uint32_t polls) {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if (done()) return true;
  }
  return false;
}

}  // namespace

ClockStatus configure_clocks(const ClockConfig& config) {
  using namespace reg::rcc_bits;
  namespace fb = reg::flash_bits;
  auto& rcc = reg::rcc();
  ClockStatus st;

  // After any reset HSION and HSIRDY are set and we are executing on some clock, so CR can
  // never read zero on silicon. QEMU models RCC as an unimplemented device that reads zero.
  if (rcc.CR == 0) {
    st.source = ClockSource::emulated;
    st.sysclk_hz = config.sysclk_hz;
    st.apb1_hz = config.sysclk_hz / 4;
    st.apb2_hz = config.sysclk_hz / 2;
    g_status = st;
    return st;
  }

  reg::set_bits(rcc.APB1ENR, kApb1Pwr);
  // Started from the bootloader, the PLL already runs the core: back to HSI first, since the
  // PLL cannot be stopped or reconfigured while it is the system clock.
  if ((rcc.CFGR & kCfgrSwsMask) != 0) {
    reg::set_bits(rcc.CR, kCrHsiOn);
    poll_until([&] { return (rcc.CR & kCrHsiRdy) != 0; }, config.ready_polls);
    reg::modify(rcc.CFGR, kCfgrSwMask, kCfgrSwHsi);
    if (!poll_until([&] { return (rcc.CFGR & kCfgrSwsMask) == 0; }, config.ready_polls)) {
      st.switch_timeout = true;
      g_status = st;
      return st;
    }
  }
  reg::set_bits(rcc.CR, kCrHseOn);
  bool use_hse = poll_until([&] { return (rcc.CR & kCrHseRdy) != 0; }, config.ready_polls);
  if (!use_hse) {
    st.hse_timeout = true;
    reg::clear_bits(rcc.CR, kCrHseOn);
  }
  const std::uint32_t pll_in_hz = use_hse ? config.hse_hz : 16'000'000u;
  const auto pll = solve_pll(pll_in_hz, config.sysclk_hz);
  if (!pll) {
    g_status = st;  // a configuration error: stay on HSI
    return st;
  }

  // Wait states before raising the clock (RM0090 §3.5.1), with prefetch and caches.
  reg::flash_if().ACR =
      fb::kAcrPrften | fb::kAcrIcen | fb::kAcrDcen | flash_wait_states(config.sysclk_hz);
  // AHB /1, APB1 /4 (max 42 MHz), APB2 /2 (max 84 MHz).
  reg::modify(rcc.CFGR, (0xFu << 4) | (0x7u << 10) | (0x7u << 13), (0x5u << 10) | (0x4u << 13));
  reg::clear_bits(rcc.CR, kCrPllOn);
  rcc.PLLCFGR = pllcfgr_value(*pll, use_hse);
  reg::set_bits(rcc.CR, kCrPllOn);
  if (!poll_until([&] { return (rcc.CR & kCrPllRdy) != 0; }, config.ready_polls)) {
    st.pll_timeout = true;
    reg::clear_bits(rcc.CR, kCrPllOn);
    reg::flash_if().ACR = fb::kAcrPrften | fb::kAcrIcen | fb::kAcrDcen;
    reg::modify(rcc.CFGR, (0x7u << 10) | (0x7u << 13), 0);
    g_status = st;
    return st;
  }
  reg::modify(rcc.CFGR, kCfgrSwMask, kCfgrSwPll);
  if (!poll_until([&] { return (rcc.CFGR & kCfgrSwsMask) == kCfgrSwsPll; }, config.ready_polls)) {
    st.switch_timeout = true;
    g_status = st;
    return st;
  }
  st.source = use_hse ? ClockSource::pll_from_hse : ClockSource::pll_from_hsi;
  st.sysclk_hz = config.sysclk_hz;
  st.apb1_hz = config.sysclk_hz / 4;
  st.apb2_hz = config.sysclk_hz / 2;
  g_status = st;
  return st;
}

const ClockStatus& clock_status() {
  return g_status;
}

}  // namespace vergence::board
