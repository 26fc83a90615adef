#include "vergence/link/clock_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vergence::link {
namespace {

// Exchanges against a node clock node = host * (1 + drift) + offset with random one-way delays
// (some of them long, as when a queue holds a frame).
ClockSync simulate(double offset_us, double drift_ppm, int n, std::uint32_t seed) {
  ClockSync sync;
  std::mt19937 rng{seed};
  std::exponential_distribution<double> queueing{1.0 / 300.0};
  const auto node = [&](double host) { return host * (1 + drift_ppm * 1e-6) + offset_us; };
  double host = 1e9;
  for (int i = 0; i < n; ++i) {
    const double t0 = host;
    const double up = 100 + (i % 5 == 0 ? queueing(rng) : 0.0);
    const double turn = 30;
    const double down = 100 + (i % 7 == 0 ? queueing(rng) : 0.0);
    const double t1 = node(t0 + up);
    const double t2 = node(t0 + up + turn);
    const double t3 = t0 + up + turn + down;
    sync.add(static_cast<std::uint64_t>(t0), static_cast<std::uint64_t>(t1),
             static_cast<std::uint64_t>(t2), static_cast<std::uint64_t>(t3));
    host += 500'000;  // every 0.5 s
  }
  return sync;
}

TEST(ClockSyncTest, RecoversOffsetAndDrift) {
  const double offset = -3.2e6;
  const double drift = 55;
  const auto sync = simulate(offset, drift, 32, 1);
  const double host_now = 1e9 + 31 * 500'000.0;
  const double true_offset = host_now * drift * 1e-6 + offset;
  EXPECT_NEAR(sync.offset_us(host_now), true_offset, 5.0);
  EXPECT_NEAR(sync.drift_ppm(), drift, 1.0);
  const double node_now = host_now + true_offset;
  EXPECT_NEAR(sync.host_from_node_us(node_now), host_now, 5.0);
  EXPECT_NEAR(sync.node_from_host_us(host_now), node_now, 5.0);
}

TEST(ClockSyncTest, OneSampleGivesOffsetWithoutDrift) {
  ClockSync sync;
  EXPECT_FALSE(sync.valid());
  sync.add(1000, 6000, 6010, 1210);  // symmetric 100 µs each way
  ASSERT_TRUE(sync.valid());
  EXPECT_DOUBLE_EQ(sync.offset_us(1105), 4900.0);
  EXPECT_DOUBLE_EQ(sync.drift_ppm(), 0.0);
  EXPECT_DOUBLE_EQ(sync.last_delay_us(), 200.0);
}

TEST(ClockSyncTest, UnwrapsThirtyTwoBitStamps) {
  ClockSync sync;
  const std::uint64_t node_base = (std::uint64_t{3} << 32) + 100;  // just after a wrap
  sync.add(1'000'000, node_base, node_base, 1'000'000);
  // A stamp taken just before the wrap belongs to the previous period.
  EXPECT_EQ(sync.unwrap_node_us(0xFFFFFF00U, 1'000'000), (std::uint64_t{2} << 32) + 0xFFFFFF00U);
  EXPECT_EQ(sync.unwrap_node_us(150, 1'000'000), (std::uint64_t{3} << 32) + 150);
}

TEST(SequenceTrackerTest, GapsDuplicatesAndWrap) {
  SequenceTracker t;
  EXPECT_EQ(t.observe(65533), 0U);
  EXPECT_EQ(t.observe(65534), 0U);
  EXPECT_EQ(t.observe(1), 2U);  // 65535 and 0 were lost, across the wrap
  EXPECT_EQ(t.observe(1), 0U);  // duplicate
  EXPECT_EQ(t.observe(0), 0U);  // late
  EXPECT_EQ(t.observe(2), 0U);
  EXPECT_EQ(t.observe(10), 7U);
  EXPECT_EQ(t.received(), 7U);
  EXPECT_EQ(t.lost(), 9U);
  EXPECT_EQ(t.gaps(), 2U);
  EXPECT_EQ(t.stale(), 2U);
  t.reset();
  EXPECT_EQ(t.observe(500), 0U);  // after a node reset the numbering starts afresh
}

}  // namespace
}  // namespace vergence::link
