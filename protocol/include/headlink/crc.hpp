// CRC-32 (IEEE 802.3, the zlib/PNG one) and CRC-16/CCITT-FALSE, table driven, constexpr.
// Used by the stream framing (CRC-32), the CAN multi-frame transfers (CRC-16) and the
// bootloader/image checks (CRC-32). Freestanding: no heap, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace headlink {

namespace detail {

constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k)
      c = (c & 1U) != 0U ? (0xEDB88320U ^ (c >> 1)) : (c >> 1);
    table[i] = c;
  }
  return table;
}

constexpr std::array<std::uint16_t, 256> make_crc16_table() {
  std::array<std::uint16_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i << 8;
    for (int k = 0; k < 8; ++k)
      c = (c & 0x8000U) != 0U ? ((c << 1) ^ 0x1021U) : (c << 1);
    table[i] = static_cast<std::uint16_t>(c & 0xFFFFU);
  }
  return table;
}

inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
inline constexpr std::array<std::uint16_t, 256> kCrc16Table = make_crc16_table();

}  // namespace detail

/// Incremental CRC-32 (reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF).
/// check("123456789") == 0xCBF43926.
class Crc32 {
 public:
  constexpr void update(std::span<const std::uint8_t> bytes) {
    for (const std::uint8_t b : bytes) {
      state_ = detail::kCrc32Table[(state_ ^ b) & 0xFFU] ^ (state_ >> 8);
    }
  }
  constexpr void update(std::uint8_t b) {
    state_ = detail::kCrc32Table[(state_ ^ b) & 0xFFU] ^ (state_ >> 8);
  }
  [[nodiscard]] constexpr std::uint32_t value() const { return state_ ^ 0xFFFFFFFFU; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFU;
};

[[nodiscard]] constexpr std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  Crc32 c;
  c.update(bytes);
  return c.value();
}

/// Incremental CRC-16/CCITT-FALSE (polynomial 0x1021, init 0xFFFF, no reflection, no final
/// XOR). check("123456789") == 0x29B1. The CRC of CAN multi-frame transfers.
class Crc16 {
 public:
  constexpr void update(std::span<const std::uint8_t> bytes) {
    for (const std::uint8_t b : bytes)
      update(b);
  }
  constexpr void update(std::uint8_t b) {
    state_ = static_cast<std::uint16_t>(detail::kCrc16Table[((state_ >> 8) ^ b) & 0xFFU] ^
                                        static_cast<std::uint16_t>(state_ << 8));
  }
  [[nodiscard]] constexpr std::uint16_t value() const { return state_; }

 private:
  std::uint16_t state_ = 0xFFFFU;
};

[[nodiscard]] constexpr std::uint16_t crc16(std::span<const std::uint8_t> bytes) {
  Crc16 c;
  c.update(bytes);
  return c.value();
}

namespace detail {
inline constexpr std::array<std::uint8_t, 9> kCrcCheckInput{'1', '2', '3', '4', '5',
                                                            '6', '7', '8', '9'};
static_assert(crc32(kCrcCheckInput) == 0xCBF43926U, "CRC-32 check value");
static_assert(crc16(kCrcCheckInput) == 0x29B1U, "CRC-16/CCITT-FALSE check value");
}  // namespace detail

}  // namespace headlink
