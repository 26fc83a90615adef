#include "vergence/plant/encoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vergence::plant {
namespace {

constexpr double kRev = 2.0 * std::numbers::pi;

EncoderParams params(std::int64_t cpr) {
  EncoderParams p;
  p.counts_per_rev = cpr;
  return p;
}

TEST(Encoder, QuantisesRelativeToPowerOnWithFloor) {
  Encoder e(params(1000), 0.0, 1);
  e.sample(0.25 * kRev + 1e-9);
  EXPECT_EQ(e.count(), 250);
  e.sample(-0.0004 * kRev);  // just below zero: floor gives −1
  EXPECT_EQ(e.count(), -1);
  e.sample(3.0 * kRev + 0.5 * kRev / 1000.0);
  EXPECT_EQ(e.count(), 3000);
  Encoder offset(params(1000), 0.1 * kRev + 1e-9, 1);
  offset.sample(0.1 * kRev + 1e-9);
  EXPECT_EQ(offset.count(), 0);
}

TEST(Encoder, IndexLatchesTheExactCountOncePerRevolution) {
  EncoderParams p = params(1000);
  p.index_angle_rad = 0.25 * kRev;  // mark at count 250 of each revolution
  Encoder e(p, 0.0, 1);
  double angle = 0.0;
  int latches = 0;
  for (int k = 0; k < 3000; ++k) {  // three revolutions forward in 1/1000-rev steps
    angle += kRev / 1000.0 * 1.0;
    e.update(angle, 1e-4);
    if (e.index_latched()) {
      EXPECT_EQ(e.index_count(), 250 + 1000 * latches);
      ++latches;
      e.clear_index();
    }
  }
  EXPECT_EQ(latches, 3);
  // Backwards over the last mark: the same count is latched again.
  for (int k = 0; k < 900; ++k) {
    angle -= kRev / 1000.0;
    e.update(angle, 1e-4);
  }
  ASSERT_TRUE(e.index_latched());
  EXPECT_EQ(e.index_count(), 2250);
}

TEST(Encoder, IndexIsNotMissedAtSpeed) {
  EncoderParams p = params(1000);
  Encoder e(p, 0.1, 1);
  e.update(0.1 + 0.99 * kRev, 1e-4);  // almost a revolution (past the mark) in one update
  EXPECT_TRUE(e.index_latched());
}

TEST(Encoder, DeadEncoderFreezesAndGlitchesOffsetTheCount) {
  Encoder e(params(1000), 0.0, 1);
  e.sample(0.1 * kRev + 1e-9);
  EXPECT_EQ(e.count(), 100);
  e.inject_glitch(-3);
  e.sample(0.1 * kRev + 1e-9);
  EXPECT_EQ(e.count(), 97);
  e.set_dead(true);
  e.sample(0.5 * kRev);
  EXPECT_EQ(e.count(), 97);
  e.set_dead(false);
  e.sample(0.5 * kRev + 1e-9);
  EXPECT_EQ(e.count(), 497);
}

TEST(Encoder, RandomGlitchesOccurAtTheConfiguredRate) {
  EncoderParams p = params(1000);
  p.glitch_rate_hz = 50.0;
  p.glitch_counts = 1;
  Encoder e(p, 0.0, 3);
  int changes = 0;
  std::int64_t last = 0;
  const int n = 100000;  // 10 s at 10 kHz: expect 500 glitches
  for (int k = 0; k < n; ++k) {
    e.update(0.0005, 1e-4);
    e.sample(0.0005);
    if (e.count() != last) ++changes;
    last = e.count();
  }
  EXPECT_NEAR(changes, 500, 5.0 * std::sqrt(500.0));
}

TEST(Encoder, NoiseDithersAroundTheTrueAngle) {
  EncoderParams p = params(1000);
  p.noise_rad = 2.0 * kRev / 1000.0;  // two counts of jitter
  Encoder e(p, 0.0, 5);
  const double truth = 100.5 * kRev / 1000.0;
  double sum = 0.0;
  bool varied = false;
  for (int k = 0; k < 20000; ++k) {
    e.sample(truth);
    sum += static_cast<double>(e.count());
    varied = varied || e.count() != 100;
  }
  EXPECT_TRUE(varied);
  EXPECT_NEAR(sum / 20000.0, 100.0, 0.1);  // floor of the mean angle 100.5 → 100 on average
}

}  // namespace
}  // namespace vergence::plant
