#include <gtest/gtest.h>

#include <vector>

#include "vergence/board/quadrature.hpp"
#include "vergence/board/ring.hpp"

namespace {

using namespace vergence::board;

TEST(ByteRing, FillsToCapacityAndKeepsOrderAcrossWrap) {
  ByteRing<8> r;
  EXPECT_TRUE(r.empty());
  for (std::uint8_t i = 0; i < 8; ++i)
    EXPECT_TRUE(r.push(i));
  EXPECT_TRUE(r.full());
  EXPECT_FALSE(r.push(99));
  std::uint8_t b = 0;
  for (std::uint8_t round = 0; round < 100; ++round) {
    ASSERT_TRUE(r.pop(b));
    EXPECT_EQ(b, static_cast<std::uint8_t>(round));
    ASSERT_TRUE(r.push(static_cast<std::uint8_t>(round + 8)));
  }
  EXPECT_EQ(r.size(), 8u);
  std::vector<std::uint8_t> out(20);
  EXPECT_EQ(r.pop(out), 8u);
  EXPECT_EQ(out[0], 100);
  EXPECT_TRUE(r.empty());
  EXPECT_FALSE(r.pop(b));
}

TEST(ByteRing, SpanPushStopsWhenFull) {
  ByteRing<4> r;
  const std::uint8_t data[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(r.push(data), 4u);
  EXPECT_EQ(r.free_space(), 0u);
  r.clear();
  EXPECT_TRUE(r.empty());
}

// Quadrature levels (A, B) for position p (x4): 00, 01, 11, 10 counting up.
std::pair<bool, bool> levels(int p) {
  static constexpr bool a[4] = {false, false, true, true};
  static constexpr bool b[4] = {false, true, true, false};
  const int k = ((p % 4) + 4) % 4;
  return {a[k], b[k]};
}

TEST(SoftQuadrature, CountsBothDirectionsAndWraps16Bits) {
  SoftQuadrature q;
  q.reset(false, false);
  for (int p = 1; p <= 10; ++p)
    q.on_edge(levels(p).first, levels(p).second);
  EXPECT_EQ(q.count(), 10);
  for (int p = 9; p >= -3; --p)
    q.on_edge(levels(p).first, levels(p).second);
  EXPECT_EQ(q.count(), static_cast<std::uint16_t>(-3));
  EXPECT_EQ(q.missed_edges(), 0u);
}

TEST(SoftQuadrature, AMissedEdgeIsCountedNotGuessed) {
  SoftQuadrature q;
  q.reset(false, false);
  q.on_edge(true, true);  // 00 -> 11: both lines changed
  EXPECT_EQ(q.count(), 0);
  EXPECT_EQ(q.missed_edges(), 1u);
  q.on_edge(true, false);  // 11 -> 10: +1 from the new state
  EXPECT_EQ(q.count(), 1);
}

TEST(SoftQuadrature, RepeatedLevelsDoNotCount) {
  SoftQuadrature q;
  q.reset(false, true);
  q.on_edge(false, true);
  EXPECT_EQ(q.count(), 0);
}

}  // namespace
