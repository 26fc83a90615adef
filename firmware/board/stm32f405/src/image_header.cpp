// The application's header area: 512 bytes at the start of the slot, erased-looking until the
// build's stamping step writes the real header into the ELF (headlink/image.hpp). An image that
// was linked but not stamped therefore has no magic, and the bootloader will not start it.
#include <array>
#include <cstdint>

#include "headlink/image.hpp"

namespace {

constexpr std::array<std::uint8_t, headlink::image::kHeaderAreaBytes> erased_header() {
  std::array<std::uint8_t, headlink::image::kHeaderAreaBytes> a{};
  for (auto& b : a)
    b = 0xFF;
  return a;
}

}  // namespace

// Kept by KEEP(*(.image_header)) in app.ld; external linkage so that it is emitted.
extern const std::array<std::uint8_t, headlink::image::kHeaderAreaBytes> g_image_header;
[[gnu::section(".image_header")]] const std::array<std::uint8_t, headlink::image::kHeaderAreaBytes>
    g_image_header = erased_header();
