// Test helper: fills any headlink message with random, valid field values (enums inside their
// range, bools 0/1, byte strings of random length), driven by the message's own field list.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <type_traits>

#include "headlink/messages.hpp"

namespace headlink::testing {

struct RandomFiller {
  std::mt19937_64& rng;

  template <class T>
  void fill(T& f) {
    if constexpr (std::is_same_v<T, bool>) {
      f = (rng() & 1U) != 0U;
    } else if constexpr (std::is_same_v<T, MessageId>) {
      f = static_cast<MessageId>(rng() & 0xFFU);
    } else if constexpr (WireEnum<T>) {
      f = static_cast<T>(rng() % EnumTraits<T>::kNames.size());
    } else if constexpr (std::is_integral_v<T>) {
      // Mix extremes in: they catch sign and width errors that uniform values rarely hit.
      switch (rng() % 8U) {
        case 0:
          f = std::numeric_limits<T>::min();
          break;
        case 1:
          f = std::numeric_limits<T>::max();
          break;
        case 2:
          f = T{0};
          break;
        default:
          f = static_cast<T>(rng());
          break;
      }
    } else {
      fill_compound(f);
    }
  }
  template <class T, std::size_t N>
  void fill_compound(std::array<T, N>& a) {
    for (T& x : a)
      fill(x);
  }
  template <std::size_t N>
  void fill_compound(Bytes<N>& b) {
    b = {};
    b.size = static_cast<std::uint8_t>(rng() % (N + 1));
    for (std::size_t i = 0; i < b.size; ++i)
      b.data[i] = static_cast<std::uint8_t>(rng());
  }
  template <class T>
  void operator()(T& f, const FieldInfo& /*info*/) {
    fill(f);
  }
};

template <Message M>
M random_message(std::mt19937_64& rng) {
  M m{};
  RandomFiller filler{rng};
  M::fields(m, filler);
  return m;
}

}  // namespace headlink::testing
