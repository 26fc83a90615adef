#include "vergence/board/iwdg.hpp"

#include "vergence/board/regs.hpp"

namespace vergence::board {
namespace {

constexpr std::uint32_t kKeyStart = 0xCCCC, kKeyUnlock = 0x5555, kKeyRefresh = 0xAAAA;
constexpr std::uint32_t kSrPvu = 1u << 0, kSrRvu = 1u << 1;
// The LSI needs up to a few of its cycles per register update; at 168 MHz a poll takes a few
// core cycles, so 1M polls are tens of ms, far more than an update needs.
constexpr std::uint32_t kUpdatePolls = 1'000'000;

}  // namespace

bool iwdg_start(const IwdgTiming& timing) {
  auto& w = reg::iwdg();
  w.KR = kKeyStart;  // also starts the LSI
  w.KR = kKeyUnlock;
  w.PR = timing.prescaler_code;
  w.RLR = timing.reload;
  bool updated = false;
  for (std::uint32_t i = 0; i < kUpdatePolls; ++i) {
    if ((w.SR & (kSrPvu | kSrRvu)) == 0) {
      updated = true;
      break;
    }
  }
  w.KR = kKeyRefresh;  // load the new reload (and lock PR/RLR again)
  return updated;
}

void iwdg_refresh() {
  reg::iwdg().KR = kKeyRefresh;
}

}  // namespace vergence::board
