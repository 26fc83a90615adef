// Single-producer single-consumer byte ring for an interrupt handler and the main loop.
// Capacity is a power of two; head and tail are free-running counters, so full and empty are
// told apart without a wasted slot. One side writes head, the other tail: with aligned 32-bit
// accesses on a single core this needs no lock, only the compiler barriers below.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

namespace vergence::board {

template <std::size_t N>
class ByteRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  static constexpr std::size_t kCapacity = N;

  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  [[nodiscard]] std::size_t free_space() const { return N - size(); }
  [[nodiscard]] bool empty() const { return size() == 0; }
  [[nodiscard]] bool full() const { return size() == N; }

  /// Producer side. Returns false (and stores nothing) when the ring is full.
  bool push(std::uint8_t byte) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) return false;
    buffer_[head & kMask] = byte;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Producer side: stores as many bytes as fit, returns how many.
  std::size_t push(std::span<const std::uint8_t> bytes) {
    std::size_t n = 0;
    while (n < bytes.size() && push(bytes[n]))
      ++n;
    return n;
  }

  /// Consumer side. Returns false when the ring is empty.
  bool pop(std::uint8_t& byte) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == tail) return false;
    byte = buffer_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side: takes up to out.size() bytes, returns how many.
  std::size_t pop(std::span<std::uint8_t> out) {
    std::size_t n = 0;
    while (n < out.size() && pop(out[n]))
      ++n;
    return n;
  }

  /// Consumer side: drops everything (e.g. after a framing error).
  void clear() { tail_.store(head_.load(std::memory_order_acquire), std::memory_order_release); }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(N - 1);
  std::array<std::uint8_t, N> buffer_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace vergence::board
