#include "headlink/sha256.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

namespace {

std::string hex(const headlink::Sha256::Digest& d) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (const auto b : d) {
    s += kHex[b >> 4];
    s += kHex[b & 0xF];
  }
  return s;
}

std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// FIPS 180-4 / NIST CSRC example values.
TEST(Sha256, EmptyMessage) {
  EXPECT_EQ(hex(headlink::Sha256::digest({})),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Abc) {
  EXPECT_EQ(hex(headlink::Sha256::digest(bytes("abc"))),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, TwoBlockMessage) {
  EXPECT_EQ(hex(headlink::Sha256::digest(
                bytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"))),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, MillionAs) {
  headlink::Sha256 h;
  const std::string chunk(1000, 'a');
  for (int i = 0; i < 1000; ++i)
    h.update(bytes(chunk));
  EXPECT_EQ(hex(h.finish()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Padding boundaries: 55 bytes fit one block with the length, 56..63 need a second.
TEST(Sha256, IncrementalEqualsOneShotAcrossBlockBoundaries) {
  std::vector<std::uint8_t> data(200);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i * 7 + 3);
  for (const std::size_t n : {0u, 1u, 55u, 56u, 63u, 64u, 65u, 119u, 120u, 200u}) {
    const auto whole = headlink::Sha256::digest(std::span(data).first(n));
    for (const std::size_t split : {std::size_t{0}, n / 3, n / 2, n}) {
      headlink::Sha256 h;
      h.update(std::span(data).first(split));
      h.update(std::span(data).subspan(split, n - split));
      EXPECT_EQ(h.finish(), whole) << "n=" << n << " split=" << split;
    }
  }
  // 55 and 56 bytes of 'a' (NIST-style boundary vectors computed by sha256sum).
  EXPECT_EQ(hex(headlink::Sha256::digest(bytes(std::string(55, 'a')))),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(hex(headlink::Sha256::digest(bytes(std::string(56, 'a')))),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
}

TEST(Sha256, IsConstexpr) {
  constexpr std::array<std::uint8_t, 3> abc{'a', 'b', 'c'};
  constexpr auto d = headlink::Sha256::digest(abc);
  static_assert(d[0] == 0xba && d[31] == 0xad);
  EXPECT_EQ(d[1], 0x78);
}

}  // namespace
