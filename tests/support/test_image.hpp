// A synthetic application image for the bootloader tests: a plausible vector table (stack in
// RAM, reset handler inside the image, Thumb bit) followed by pseudo-random code bytes, stamped
// with headlink::image::stamp for the STM32F405 application slot.
#pragma once

#include <cstdint>
#include <vector>

#include "headlink/image.hpp"

namespace vergence::boot::test {

inline constexpr std::uint32_t kSlotBase = 0x0801'0000u;
inline constexpr std::uint32_t kSlotBytes = 192u * 1024u;
inline constexpr std::uint32_t kRamBase = 0x2000'0000u;
inline constexpr std::uint32_t kRamBytes = 128u * 1024u;
inline constexpr headlink::image::Slot kSlot{headlink::image::BoardId::stm32f405_head_controller,
                                             kSlotBase, kSlotBytes};

inline void put_u32(std::vector<std::uint8_t>& v, std::size_t at, std::uint32_t x) {
  for (std::size_t i = 0; i < 4; ++i)
    v[at + i] = static_cast<std::uint8_t>(x >> (8 * i));
}

/// An image file (header area + payload) with `payload_bytes` (a multiple of 4) of payload.
inline std::vector<std::uint8_t> make_image(std::size_t payload_bytes, std::uint32_t seed = 1,
                                            headlink::image::Slot slot = kSlot,
                                            headlink::image::Version version = {1, 2, 3}) {
  std::vector<std::uint8_t> image(headlink::image::kHeaderAreaBytes + payload_bytes);
  std::uint32_t x = seed * 2654435761u + 1;
  for (std::size_t i = headlink::image::kHeaderAreaBytes; i < image.size(); ++i) {
    x = x * 1664525u + 1013904223u;
    image[i] = static_cast<std::uint8_t>(x >> 24);
  }
  const std::size_t vt = headlink::image::kHeaderAreaBytes;
  put_u32(image, vt + 0, kRamBase + 0x1'0000u);            // initial SP
  put_u32(image, vt + 4, slot.address + 0x200u + 0x189u);  // reset handler | 1
  headlink::image::stamp(image, slot, version, "head-controller");
  return image;
}

}  // namespace vergence::boot::test

namespace vergence::boot::test {

/// An image of `version` for the head controller's slot, or for another board.
inline std::vector<std::uint8_t> make_image(headlink::image::Version version,
                                            std::size_t payload_bytes = 20000,
                                            std::uint32_t board = 1) {
  const headlink::image::Slot slot{static_cast<headlink::image::BoardId>(board), kSlotBase,
                                   kSlotBytes};
  return make_image(payload_bytes, version.major + 1u, slot, version);
}

}  // namespace vergence::boot::test
