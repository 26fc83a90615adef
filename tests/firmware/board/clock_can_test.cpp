#include <gtest/gtest.h>

#include "vergence/board/can_config.hpp"
#include "vergence/board/pll.hpp"

namespace {

using namespace vergence::board;

TEST(Pll, EightMegahertzCrystalGives168MhzAnd48MhzUsb) {
  const auto c = solve_pll(8'000'000, 168'000'000);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->m, 8u);
  EXPECT_EQ(c->n, 336u);
  EXPECT_EQ(c->p, 2u);
  EXPECT_EQ(c->q, 7u);
  EXPECT_EQ(8'000'000ull / c->m * c->n / c->p, 168'000'000ull);
  EXPECT_EQ(8'000'000ull / c->m * c->n / c->q, 48'000'000ull);
  // RM0090 §6.3.2: PLLM[5:0], PLLN[14:6], PLLP[17:16] = P/2-1, PLLSRC bit 22, PLLQ[27:24].
  EXPECT_EQ(pllcfgr_value(*c, true), 8u | (336u << 6) | (0u << 16) | (1u << 22) | (7u << 24));
}

TEST(Pll, HsiFallbackReachesTheSameClocks) {
  const auto c = solve_pll(16'000'000, 168'000'000);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->m, 16u);
  EXPECT_EQ(c->sysclk_hz, 168'000'000u);
  EXPECT_EQ(pllcfgr_value(*c, false) & (1u << 22), 0u);
}

TEST(Pll, ImpossibleTargetsAreRefused) {
  EXPECT_FALSE(solve_pll(8'000'000, 500'000'000).has_value());  // VCO out of range
  EXPECT_FALSE(solve_pll(7'372'800, 168'000'000).has_value());  // no integer M to 1 or 2 MHz
}

TEST(Pll, FlashWaitStatesFollowTable10) {
  EXPECT_EQ(flash_wait_states(16'000'000), 0u);
  EXPECT_EQ(flash_wait_states(30'000'000), 0u);
  EXPECT_EQ(flash_wait_states(30'000'001), 1u);
  EXPECT_EQ(flash_wait_states(168'000'000), 5u);
}

TEST(CanTiming, OneMegabitFrom42MhzSamplesNearCiaPoint) {
  const auto t = solve_can_timing(42'000'000, 1'000'000);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(42'000'000u / (t->prescaler * t->tq_per_bit()), 1'000'000u);
  EXPECT_EQ(42'000'000u % (t->prescaler * t->tq_per_bit()), 0u);
  EXPECT_GE(t->sample_point_permille(), 800u);
  EXPECT_LE(t->sample_point_permille(), 900u);
  EXPECT_EQ(t->prescaler, 3u);  // 14 quanta: 1 + 11 + 2, 85.7 %
  EXPECT_EQ(t->bs1_tq, 11u);
  EXPECT_EQ(t->bs2_tq, 2u);
  // BTR: BRP[9:0] = prescaler-1, TS1[19:16] = bs1-1, TS2[22:20] = bs2-1, SJW[25:24].
  EXPECT_EQ(t->btr(), 2u | (10u << 16) | (1u << 20) | ((t->sjw_tq - 1) << 24));
}

TEST(CanTiming, OtherBitratesAndFailures) {
  for (const std::uint32_t rate : {125'000u, 250'000u, 500'000u, 1'000'000u}) {
    const auto t = solve_can_timing(42'000'000, rate);
    ASSERT_TRUE(t.has_value()) << rate;
    EXPECT_EQ(std::uint64_t{t->prescaler} * t->tq_per_bit() * rate, 42'000'000u) << rate;
    EXPECT_LE(t->bs1_tq, 16u);
    EXPECT_LE(t->bs2_tq, 8u);
  }
  EXPECT_FALSE(solve_can_timing(42'000'000, 0).has_value());
  EXPECT_FALSE(solve_can_timing(42'000'000, 2'000'000).has_value());  // above classic CAN
  EXPECT_FALSE(solve_can_timing(42'000'000, 900'000).has_value());    // no exact prescaler
}

TEST(CanFilter, ExtendedFilterForOurDestination) {
  // headlink's 29-bit id carries the destination in bits 17..11.
  const CanFilter f{10u << 11, 0x7Fu << 11, true, 0};
  const auto w = filter_words(f);
  EXPECT_EQ(w.fr1, ((10u << 11) << 3) | (1u << 2));
  EXPECT_EQ(w.fr2, ((0x7Fu << 11) << 3) | (1u << 2) | (1u << 1));
  // A frame's identifier register for destination 10 from node 1 matches; for node 11 not.
  auto rir = [](std::uint32_t id) { return (id << 3) | (1u << 2); };
  const std::uint32_t ours = (6u << 26) | (0x52u << 18) | (10u << 11) | (1u << 4);
  const std::uint32_t other = (6u << 26) | (0x52u << 18) | (11u << 11) | (1u << 4);
  EXPECT_EQ(rir(ours) & w.fr2, w.fr1 & w.fr2);
  EXPECT_NE(rir(other) & w.fr2, w.fr1 & w.fr2);
  // A standard frame with the same bits fails on IDE.
  EXPECT_NE(((ours & 0x7FFu) << 21) & w.fr2, w.fr1 & w.fr2);
}

TEST(CanFilter, StandardFilterLayout) {
  const auto w = filter_words({0x123, 0x7FF, false, 0});
  EXPECT_EQ(w.fr1, 0x123u << 21);
  EXPECT_EQ(w.fr2, (0x7FFu << 21) | (1u << 2) | (1u << 1));
}

}  // namespace
