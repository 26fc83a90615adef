// Quadrature decoding in software (register-free, so it is tested on the host).
#pragma once

#include <cstdint>

namespace vergence::board {

/// Quadrature decoding in software, for the base's slow encoders (drive wheel, steering) that
/// have no encoder timer left: the edge interrupts of both lines call on_edge() with the new
/// levels. x4 decoding like the timers; an impossible transition (both lines changed, an edge
/// was missed) is counted, not guessed.
class SoftQuadrature {
 public:
  /// a, b: line levels now. Call from the edge interrupt of either line.
  void on_edge(bool a, bool b) {
    const std::uint8_t state = static_cast<std::uint8_t>((a ? 2u : 0u) | (b ? 1u : 0u));
    // Gray sequence 00 -> 01 -> 11 -> 10 -> 00 counts up.
    constexpr std::int8_t kStep[16] = {0, 1, -1, 2, -1, 0, 2, 1, 1, 2, 0, -1, 2, -1, 1, 0};
    const std::int8_t step = kStep[(state_ << 2) | state];
    if (step == 2) {
      ++missed_edges_;
    } else {
      count_ = static_cast<std::uint16_t>(count_ + static_cast<std::uint16_t>(step));
    }
    state_ = state;
  }
  void reset(bool a, bool b) {
    state_ = static_cast<std::uint8_t>((a ? 2u : 0u) | (b ? 1u : 0u));
    count_ = 0;
  }
  [[nodiscard]] std::uint16_t count() const { return count_; }
  [[nodiscard]] std::uint32_t missed_edges() const { return missed_edges_; }

 private:
  volatile std::uint16_t count_ = 0;
  std::uint8_t state_ = 0;
  std::uint32_t missed_edges_ = 0;
};

}  // namespace vergence::board
