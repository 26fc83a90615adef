// bxCAN arithmetic kept free of registers (checked on the host): bit timing and acceptance
// filter words (RM0090 §32.7.7, §32.7.4).
#pragma once

#include <cstdint>
#include <optional>

namespace vergence::board {

struct CanBitTiming {
  std::uint32_t prescaler = 0;  ///< 1..1024 (BRP + 1)
  std::uint32_t bs1_tq = 0;     ///< 1..16 time quanta before the sample point (prop + phase 1)
  std::uint32_t bs2_tq = 0;     ///< 1..8 time quanta after it
  std::uint32_t sjw_tq = 0;     ///< 1..4
  [[nodiscard]] constexpr std::uint32_t tq_per_bit() const { return 1 + bs1_tq + bs2_tq; }
  /// Sample point in per mille of the bit.
  [[nodiscard]] constexpr std::uint32_t sample_point_permille() const {
    return 1000u * (1 + bs1_tq) / tq_per_bit();
  }
  /// The BTR register value (without the loop-back/silent bits).
  [[nodiscard]] constexpr std::uint32_t btr() const {
    return (prescaler - 1) | ((bs1_tq - 1) << 16) | ((bs2_tq - 1) << 20) | ((sjw_tq - 1) << 24);
  }
};

/// Exact bit timing for `bitrate` from the APB1 clock, with 8..25 quanta per bit, choosing the
/// sample point nearest `sample_point_permille` (CiA 301 recommends 875 at 1 Mbit/s) and, among
/// equals, the most quanta per bit. nullopt if no prescaler divides the clock exactly.
constexpr std::optional<CanBitTiming> solve_can_timing(std::uint32_t pclk_hz, std::uint32_t bitrate,
                                                       std::uint32_t sample_point_permille = 875) {
  std::optional<CanBitTiming> best;
  std::uint32_t best_error = ~0u;
  if (bitrate == 0 || bitrate > 1'000'000) return best;  // classic CAN tops out at 1 Mbit/s
  for (std::uint32_t tq = 25; tq >= 8; --tq) {
    const std::uint64_t tq_hz = std::uint64_t{bitrate} * tq;
    if (pclk_hz % tq_hz != 0) continue;
    const auto prescaler = static_cast<std::uint32_t>(pclk_hz / tq_hz);
    if (prescaler < 1 || prescaler > 1024) continue;
    for (std::uint32_t bs2 = 1; bs2 <= 8; ++bs2) {
      const std::uint32_t bs1 = tq - 1 - bs2;
      if (bs1 < 1 || bs1 > 16) continue;
      CanBitTiming t{prescaler, bs1, bs2, bs2 < 4 ? bs2 : 4};
      const std::uint32_t sp = t.sample_point_permille();
      const std::uint32_t err =
          sp > sample_point_permille ? sp - sample_point_permille : sample_point_permille - sp;
      if (err < best_error) {
        best_error = err;
        best = t;
      }
    }
  }
  return best;
}

/// One 32-bit mask filter: a frame is accepted when (frame_id & mask) == (id & mask), for
/// frames of the given identifier kind (the IDE bit is always compared).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
  std::uint8_t fifo = 0;  ///< 0 or 1
};

struct CanFilterWords {
  std::uint32_t fr1 = 0;  ///< identifier
  std::uint32_t fr2 = 0;  ///< mask
};

/// FR1/FR2 for a filter in 32-bit mask mode: the identifier registers' layout
/// (STID[31:21], EXID[17:0] at [20:3], IDE at 2, RTR at 1). RTR is compared and must be 0:
/// headlink sends no remote frames.
constexpr CanFilterWords filter_words(const CanFilter& f) {
  constexpr std::uint32_t kIde = 1u << 2, kRtr = 1u << 1;
  if (f.extended) {
    return {((f.id & 0x1FFF'FFFFu) << 3) | kIde, ((f.mask & 0x1FFF'FFFFu) << 3) | kIde | kRtr};
  }
  return {(f.id & 0x7FFu) << 21, ((f.mask & 0x7FFu) << 21) | kIde | kRtr};
}

}  // namespace vergence::board
