// GPIO pins (RM0090 §8). A Pin is a value; the free functions configure and drive it.
#pragma once

#include <cstdint>

#include "vergence/board/regs.hpp"

namespace vergence::board {

enum class Port : std::uint8_t { a = 0, b, c, d, e, f, g, h, i };

struct Pin {
  Port port;
  std::uint8_t number;  ///< 0..15
  friend constexpr bool operator==(const Pin&, const Pin&) = default;
};

enum class Pull : std::uint8_t { none = 0, up = 1, down = 2 };
enum class Speed : std::uint8_t { low = 0, medium = 1, high = 2, very_high = 3 };

void gpio_enable_clock(Port port);
void gpio_output(Pin pin, bool initial_level, Speed speed = Speed::low, bool open_drain = false);
void gpio_input(Pin pin, Pull pull);
void gpio_alternate(Pin pin, std::uint8_t function, Speed speed = Speed::very_high,
                    Pull pull = Pull::none);

inline void gpio_write(Pin pin, bool level) {
  const auto n = static_cast<std::uint32_t>(pin.number);
  reg::gpio(static_cast<unsigned>(pin.port)).BSRR = level ? (1u << n) : (1u << (n + 16));
}
inline bool gpio_read(Pin pin) {
  return ((reg::gpio(static_cast<unsigned>(pin.port)).IDR >> pin.number) & 1u) != 0;
}

enum class Edge : std::uint8_t { rising = 1, falling = 2, both = 3 };

/// Routes `pin` to its EXTI line (line = pin number) and unmasks it for `edge`.
void exti_route(Pin pin, Edge edge);
/// Clears and returns whether the EXTI line's pending flag was set.
inline bool exti_take_pending(unsigned line) {
  const std::uint32_t bit = 1u << line;
  if ((reg::exti().PR & bit) == 0) return false;
  reg::exti().PR = bit;  // rc_w1
  return true;
}

}  // namespace vergence::board
