// The one angle wrap of the host libraries (slam's filter and models, the navigator, the grid's
// poses and merging, the run's error metrics all call it).
#include "vergence/common/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace {

using vergence::common::wrap_angle;
constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, LandsInTheHalfOpenIntervalWithPiKeptAndMinusPiTurnedToPi) {
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_EQ(wrap_angle(-kPi), kPi);
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0);
  EXPECT_DOUBLE_EQ(wrap_angle(-3.0 * kPi / 2.0), kPi / 2.0);
  std::mt19937_64 rng{17};
  std::uniform_real_distribution<double> any(-1e6, 1e6);
  for (int i = 0; i < 100'000; ++i) {
    const double a = any(rng);
    const double w = wrap_angle(a);
    ASSERT_GT(w, -kPi) << a;
    ASSERT_LE(w, kPi) << a;
    ASSERT_EQ(wrap_angle(w), w) << a;  // idempotent
    // The same direction: within the rounding of a itself.
    ASSERT_NEAR(std::cos(w), std::cos(a), 1e-9) << a;
    ASSERT_NEAR(std::sin(w), std::sin(a), 1e-9) << a;
  }
}

TEST(WrapAngle, AnAngleAlreadyInsideIsReturnedUnchangedToTheLastBit) {
  // The EKF's heading goes through it on every step: no wrap may perturb a value that needs none.
  std::mt19937_64 rng{18};
  std::uniform_real_distribution<double> inside(-kPi, kPi);
  for (int i = 0; i < 100'000; ++i) {
    const double a = inside(rng);
    ASSERT_EQ(wrap_angle(a), a) << a;
  }
}

TEST(WrapAngle, ATurnIsSubtractedWithoutRounding) {
  // For b in (π, 3π] the exact b − 2π is a double (Sterbenz), and the wrap must give exactly
  // it; far out, the wrap is the exact remainder, not b − 2π·k rounded twice.
  std::mt19937_64 rng{19};
  std::uniform_real_distribution<double> once(kPi, 3.0 * kPi);
  for (int i = 0; i < 100'000; ++i) {
    const double b = once(rng);
    if (b == kPi) continue;
    ASSERT_EQ(wrap_angle(b), b - 2.0 * kPi) << b;
    ASSERT_EQ(wrap_angle(-b), -(b - 2.0 * kPi) == -kPi ? kPi : -(b - 2.0 * kPi)) << -b;
  }
  EXPECT_EQ(wrap_angle(1e6), std::remainder(1e6, 2.0 * kPi));
}

TEST(WrapAngle, NotANumberAndInfinitiesPassThrough) {
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(wrap_angle(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(wrap_angle(-std::numeric_limits<double>::infinity()),
            -std::numeric_limits<double>::infinity());
}

}  // namespace
