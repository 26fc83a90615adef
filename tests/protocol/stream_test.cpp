// Stream mapping: COBS + CRC-32 frames decoded a byte at a time, resynchronisation after
// garbage, the maximum length, and the typed errors.
#include "headlink/stream.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "random_message.hpp"

namespace headlink::stream {
namespace {

std::vector<std::uint8_t> frame_of(std::uint8_t id, const std::vector<std::uint8_t>& payload,
                                   std::uint8_t src = 10, std::uint8_t dst = 1) {
  std::array<std::uint8_t, kMaxEncodedBytes> out{};
  const auto r = encode_frame(id, src, dst, payload, out);
  EXPECT_TRUE(r.ok());
  return {out.begin(), out.begin() + static_cast<long>(r.value)};
}

struct Collected {
  std::vector<std::vector<std::uint8_t>> payloads;
  std::vector<std::uint8_t> ids;
};

Collected feed(Deframer& d, const std::vector<std::uint8_t>& bytes) {
  Collected c;
  d.push(bytes, 0, [&](const Envelope& e) {
    c.payloads.emplace_back(e.payload.begin(), e.payload.end());
    c.ids.push_back(e.message_id);
  });
  return c;
}

TEST(Stream, NoZeroInsideAFrameAndOneDelimiter) {
  std::mt19937_64 rng(5);
  for (std::size_t n = 0; n <= kMaxPayloadBytes; ++n) {
    std::vector<std::uint8_t> p(n);
    for (auto& b : p)
      b = (rng() % 3U == 0U) ? 0 : static_cast<std::uint8_t>(rng());
    const auto f = frame_of(0x20, p);
    ASSERT_LE(f.size(), max_encoded_size(n));
    ASSERT_LE(f.size(), kMaxEncodedBytes);
    EXPECT_EQ(f.back(), kDelimiter);
    EXPECT_EQ(std::count(f.begin(), f.end(), kDelimiter), 1) << n;
    Deframer d;
    const auto c = feed(d, f);
    ASSERT_EQ(c.payloads.size(), 1U) << n;
    EXPECT_EQ(c.payloads[0], p);
    EXPECT_EQ(c.ids[0], 0x20);
  }
}

TEST(Stream, EveryMessageRoundTripsByteAtATime) {
  std::mt19937_64 rng(6);
  Deframer d;
  [&]<class... Ms>(MessageList<Ms...>) {
    (
        [&] {
          const Ms m = testing::random_message<Ms>(rng);
          std::array<std::uint8_t, kMaxEncodedBytes> out{};
          const auto r = encode_message(m, 10, 1, out);
          ASSERT_TRUE(r.ok()) << Ms::kInfo.name;
          bool got = false;
          for (std::size_t i = 0; i < r.value; ++i) {
            const auto pr = d.push(out[i], 42);
            ASSERT_EQ(pr.error, Error::ok);
            if (pr.complete) {
              EXPECT_EQ(i + 1, r.value);
              EXPECT_EQ(pr.frame.source, 10);
              EXPECT_EQ(pr.frame.destination, 1);
              EXPECT_EQ(pr.frame.timestamp_us, 42U);
              Ms back{};
              ASSERT_EQ(decode(pr.frame.payload, back), Error::ok) << Ms::kInfo.name;
              EXPECT_EQ(back, m) << Ms::kInfo.name;
              got = true;
            }
          }
          EXPECT_TRUE(got) << Ms::kInfo.name;
        }(),
        ...);
  }(Catalogue{});
  EXPECT_EQ(d.counters().errors(), 0U);
}

TEST(Stream, ResynchronisesAfterGarbage) {
  std::mt19937_64 rng(7);
  const std::vector<std::uint8_t> p1{1, 2, 3, 0, 5};
  const std::vector<std::uint8_t> p2{9, 0, 0, 9};
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 50; ++i)
    bytes.push_back(static_cast<std::uint8_t>(rng() | 1U));
  bytes.push_back(kDelimiter);  // garbage ends at a delimiter ...
  const auto f1 = frame_of(0x02, p1);
  bytes.insert(bytes.end(), f1.begin(), f1.end());
  for (int i = 0; i < 20; ++i)
    bytes.push_back(static_cast<std::uint8_t>(rng()));
  bytes.push_back(kDelimiter);
  bytes.push_back(kDelimiter);  // idle delimiters are not errors
  const auto f2 = frame_of(0x03, p2);
  bytes.insert(bytes.end(), f2.begin(), f2.end());
  Deframer d;
  const auto c = feed(d, bytes);
  ASSERT_EQ(c.payloads.size(), 2U);
  EXPECT_EQ(c.payloads[0], p1);
  EXPECT_EQ(c.payloads[1], p2);
  EXPECT_GE(d.counters().errors(), 2U);
  EXPECT_EQ(d.counters()[Error::ok], 2U);
}

TEST(Stream, OverlongFrameIsTooLongAndTheNextOneDecodes) {
  std::vector<std::uint8_t> bytes(kMaxEncodedBytes + 50, 0x11);
  bytes.push_back(kDelimiter);
  const auto f = frame_of(0x02, {7, 7});
  bytes.insert(bytes.end(), f.begin(), f.end());
  Deframer d;
  const auto c = feed(d, bytes);
  EXPECT_EQ(d.counters()[Error::too_long], 1U);
  ASSERT_EQ(c.payloads.size(), 1U);
  EXPECT_EQ(c.payloads[0], (std::vector<std::uint8_t>{7, 7}));
}

TEST(Stream, CorruptionIsCaught) {
  const auto f = frame_of(0x02, {1, 2, 3, 4, 5, 6, 7, 8});
  for (std::size_t i = 0; i + 1 < f.size(); ++i) {
    for (const std::uint8_t flip : {std::uint8_t{0x01}, std::uint8_t{0x80}}) {
      auto bad = f;
      bad[i] ^= flip;
      if (bad[i] == 0) continue;  // became a delimiter: a different test
      Deframer d;
      const auto c = feed(d, bad);
      EXPECT_TRUE(c.payloads.empty()) << "byte " << i;
      EXPECT_EQ(d.counters().errors(), 1U) << "byte " << i;
    }
  }
  Deframer d;
  EXPECT_EQ(d.push(0x01).error, Error::ok);  // a frame with no content
  EXPECT_EQ(d.push(kDelimiter).error, Error::truncated);
  EXPECT_EQ(d.push(0x05).error, Error::ok);  // promises 4 bytes, ends early
  EXPECT_EQ(d.push(0x01).error, Error::ok);
  EXPECT_EQ(d.push(kDelimiter).error, Error::bad_framing);
}

TEST(Stream, EncodeRefusesOverlongPayloadAndSmallBuffer) {
  std::array<std::uint8_t, kMaxPayloadBytes + 1> big{};
  std::array<std::uint8_t, kMaxEncodedBytes + 8> out{};
  EXPECT_EQ(encode_frame(1, 2, 3, big, out).error, Error::too_long);
  std::array<std::uint8_t, 4> tiny{};
  EXPECT_EQ(encode_frame(1, 2, 3, std::span(big).first(4), tiny).error, Error::too_long);
}

}  // namespace
}  // namespace headlink::stream
