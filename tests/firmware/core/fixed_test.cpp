// Fixed-point library against a double reference, with the error bounds documented in fixed.hpp.
#include "vergence/fw/fixed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vergence::fw {
namespace {

constexpr double kQ16 = 65536.0;
constexpr double kQ31 = 2147483648.0;
constexpr double kPi = 3.14159265358979323846;

TEST(Fixed, SaturationAndRoundingShift) {
  EXPECT_EQ(saturate_i32(std::int64_t{1} << 40), kQ31Max);
  EXPECT_EQ(saturate_i32(-(std::int64_t{1} << 40)), kQ31Min);
  EXPECT_EQ(saturate_i32(-5), -5);
  EXPECT_EQ(add_sat(kQ31Max, 1), kQ31Max);
  EXPECT_EQ(add_sat(kQ31Min, -1), kQ31Min);
  EXPECT_EQ(sub_sat(kQ31Min, 1), kQ31Min);
  EXPECT_EQ(add_sat(2, 3), 5);
  EXPECT_EQ(round_shift(5, 1), 3);    // 2.5 -> 3 (half up)
  EXPECT_EQ(round_shift(-5, 1), -2);  // -2.5 -> -2 (half up)
  EXPECT_EQ(round_shift(7, 2), 2);    // 1.75 -> 2
  EXPECT_EQ(round_shift(-7, 2), -2);  // -1.75 -> -2
  EXPECT_EQ(clamp_symmetric(50, 10), 10);
  EXPECT_EQ(clamp_symmetric(-50, 10), -10);
}

TEST(Fixed, MulQ16WithinHalfLsb) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int32_t> v(-(1 << 23), 1 << 23);  // ±128
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = v(rng), b = v(rng);
    const double exact = (static_cast<double>(a) / kQ16) * (static_cast<double>(b) / kQ16);
    const double got = static_cast<double>(mul_q16(a, b)) / kQ16;
    ASSERT_LE(std::fabs(got - exact), 0.5 / kQ16 + 1e-12) << a << " * " << b;
  }
  EXPECT_EQ(mul_q16(kQ31Max, kQ31Max), kQ31Max);  // saturates
  EXPECT_EQ(mul_q16(kQ31Max, -kQ31Max), kQ31Min);
}

TEST(Fixed, MulQ31WithinHalfLsb) {
  std::mt19937 rng(8);
  std::uniform_int_distribution<std::int32_t> v(kQ31Min, kQ31Max);
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = v(rng), b = v(rng);
    const double exact = (static_cast<double>(a) / kQ31) * (static_cast<double>(b) / kQ31);
    const double got = static_cast<double>(mul_q31(a, b)) / kQ31;
    ASSERT_LE(std::fabs(got - exact), 0.5 / kQ31 + 1e-15);
  }
  EXPECT_EQ(mul_q31(kQ31Min, kQ31Min), kQ31Max);  // (-1)·(-1) saturates below 1
}

TEST(Fixed, DivQ16RoundsToNearestAndSaturates) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::int32_t> v(-(1 << 24), 1 << 24);
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = v(rng), b = v(rng);
    if (b == 0) continue;
    const double exact = static_cast<double>(a) / static_cast<double>(b);
    if (std::fabs(exact) > 32767.0) continue;
    const double got = static_cast<double>(div_q16(a, b)) / kQ16;
    ASSERT_LE(std::fabs(got - exact), 0.5 / kQ16 + 1e-12) << a << " / " << b;
  }
  EXPECT_EQ(div_q16(kQ16One, 0), kQ31Max);
  EXPECT_EQ(div_q16(-kQ16One, 0), kQ31Min);
  EXPECT_EQ(div_q16(0, 0), 0);
  EXPECT_EQ(div_q16(kQ31Max, 1), kQ31Max);  // 32768·65536 overflows -> saturates
  EXPECT_EQ(div_q16(3 * kQ16One, 2 * kQ16One), 3 * kQ16One / 2);
}

TEST(Fixed, SinCosWithinBoundOverTheCircle) {
  double worst = 0.0;
  // Every octant boundary neighbourhood plus a dense sweep.
  for (std::uint64_t k = 0; k < (1ull << 32); k += 40009) {
    const auto angle = static_cast<std::uint32_t>(k);
    const double rad = static_cast<double>(angle) * (2.0 * kPi / 4294967296.0);
    const SinCos sc = sin_cos_bam(angle);
    worst = std::max(worst, std::fabs(static_cast<double>(sc.sin_q31) / kQ31 - std::sin(rad)));
    worst = std::max(worst, std::fabs(static_cast<double>(sc.cos_q31) / kQ31 - std::cos(rad)));
  }
  for (std::uint32_t octant = 0; octant < 8; ++octant) {
    for (std::int64_t d = -3; d <= 3; ++d) {
      const auto angle = static_cast<std::uint32_t>((std::int64_t{octant} << 29) + d);
      const double rad = static_cast<double>(angle) * (2.0 * kPi / 4294967296.0);
      const SinCos sc = sin_cos_bam(angle);
      worst = std::max(worst, std::fabs(static_cast<double>(sc.sin_q31) / kQ31 - std::sin(rad)));
      worst = std::max(worst, std::fabs(static_cast<double>(sc.cos_q31) / kQ31 - std::cos(rad)));
    }
  }
  EXPECT_LE(worst, 2e-9);
  EXPECT_EQ(sin_cos_bam(0).cos_q31, kQ31Max);
  EXPECT_EQ(sin_cos_bam(0).sin_q31, 0);
  EXPECT_EQ(sin_cos_bam(1u << 30).sin_q31, kQ31Max);   // sin(π/2)
  EXPECT_EQ(sin_cos_bam(1u << 31).cos_q31, -kQ31Max);  // cos(π)
}

// sin_cos_octant multiplies through mulq31_u2 with one operand doubled; each such product
// must equal the plain Q31 product (mulq31_u) it replaces, for the operands it sees: a up to
// 2^31 (1.0), b below 2^31. (Every input of [0, π/4] was also checked offline, 1.7e9 values.)
TEST(Fixed, DoubledOperandProductEqualsTheQ31Product) {
  std::mt19937_64 rng(12);
  std::uniform_int_distribution<std::uint32_t> a_dist(0, 1u << 31);
  std::uniform_int_distribution<std::uint32_t> b_dist(0, (1u << 31) - 1);
  auto check = [](std::uint32_t a, std::uint32_t b) {
    ASSERT_EQ(detail::mulq31_u2(a, 2u * b), detail::mulq31_u(a, b)) << a << " " << b;
  };
  const std::uint32_t edges[] = {0u, 1u, 2u, (1u << 30) - 1, 1u << 30, (1u << 31) - 1, 1u << 31};
  for (const std::uint32_t a : edges) {
    for (const std::uint32_t b : edges) {
      if (b < (1u << 31)) check(a, b);
    }
  }
  for (int i = 0; i < 1000000; ++i)
    check(a_dist(rng), b_dist(rng));
}

TEST(Fixed, BamFromRad) {
  EXPECT_EQ(bam_from_rad(0.0), 0u);
  EXPECT_EQ(bam_from_rad(kPi), 1u << 31);
  EXPECT_EQ(bam_from_rad(-kPi / 2.0), 3u << 30);
  EXPECT_EQ(bam_from_rad(2.0 * kPi + kPi / 2.0), 1u << 30);
}

TEST(Fixed, ReciprocalWithinBound) {
  double worst = 0.0;
  for (std::uint32_t x = 1u << 30; x < (1u << 31) - 1000; x += 9973) {
    const double exact = kQ31 / static_cast<double>(x);
    const double got = static_cast<double>(reciprocal_q30(x)) / 1073741824.0;
    worst = std::max(worst, std::fabs(got - exact) / exact);
  }
  EXPECT_LE(worst, 2e-9);
}

TEST(Fixed, GainKeepsRelativePrecision) {
  for (double g : {1e-9, 3.7e-5, 0.01, 0.5, 1.0, 123.456, 98765.4, -0.25, -3000.0}) {
    const Gain gain = Gain::from_double(g);
    EXPECT_NEAR(gain.to_double(), g, std::fabs(g) * 2e-9) << g;
    for (std::int32_t x : {1, -1, 1000, -77777, 1 << 20, -(1 << 24)}) {
      const double exact = g * x;
      if (std::fabs(exact) > 1e15) continue;
      EXPECT_NEAR(static_cast<double>(gain.apply_exact(x)), exact, std::fabs(exact) * 3e-9 + 0.5)
          << g << " * " << x;
      // The tick's form: exactly rounded below 0.25, else a granularity of 2^(32 - shift).
      const double granularity =
          gain.shift >= 32 ? 1.0 : static_cast<double>(std::int64_t{1} << (32 - gain.shift));
      EXPECT_NEAR(static_cast<double>(gain.apply(x)), exact,
                  std::fabs(exact) * 3e-9 + 0.5 * granularity + 0.5)
          << g << " * " << x;
    }
  }
  EXPECT_EQ(Gain::from_double(0.0).apply(12345), 0);
  EXPECT_EQ(Gain::from_double(std::numeric_limits<double>::quiet_NaN()).apply(12345), 0);
}

// Gains above 2^28 (reachable through extreme parameters: a coarse encoder on a low gear
// with a stiff velocity loop) keep their sign in the tick's form.
TEST(Fixed, HugeGainsKeepTheirSign) {
  for (const double g : {3e8, 5e8, -4e8, 1e12}) {
    const Gain gain = Gain::from_double(g);
    for (const std::int32_t x : {1000, -77777, 1 << 16}) {  // granularity 2^30: not 1
      const double got = static_cast<double>(gain.apply(x));
      EXPECT_GT(got * g * x, 0.0) << g << " * " << x;
    }
  }
}

// The tick's forms of saturate_i32, clamp_symmetric(_i32) and Gain::apply are written for few
// Cortex-M4 instructions; they must equal, bit for bit, the plain definitions they replace.
std::int32_t saturate_reference(std::int64_t x) {
  if (x > kQ31Max) return kQ31Max;
  if (x < kQ31Min) return kQ31Min;
  return static_cast<std::int32_t>(x);
}
std::int32_t clamp_reference(std::int32_t x, std::int32_t limit) {
  if (x > limit) return limit;
  if (x < -limit) return -limit;
  return x;
}
std::int64_t apply_reference(const Gain& g, std::int32_t x) {
  const std::int64_t p = std::int64_t{x} * g.mantissa + g.bias;
  const auto hi = static_cast<std::int32_t>(p >> 32);
  if (g.shift >= 32) return hi >> (g.shift - 32);
  return std::int64_t{hi} * (std::int64_t{1} << (32 - g.shift));
}

TEST(Fixed, TickFormsEqualTheirDefinitions) {
  std::mt19937_64 rng(11);
  const std::int64_t edges[] = {0,
                                1,
                                -1,
                                kQ31Max,
                                std::int64_t{kQ31Max} + 1,
                                kQ31Min,
                                std::int64_t{kQ31Min} - 1,
                                std::int64_t{1} << 32,
                                -(std::int64_t{1} << 32),
                                (std::int64_t{1} << 32) - 1,
                                std::numeric_limits<std::int64_t>::max(),
                                std::numeric_limits<std::int64_t>::min()};
  const std::int32_t limits[] = {0, 1, 1000, kQ31Max / 2, kQ31Max};
  auto check = [&](std::int64_t x) {
    ASSERT_EQ(saturate_i32(x), saturate_reference(x)) << x;
    for (const std::int32_t limit : limits) {
      ASSERT_EQ(clamp_symmetric_i32(x, limit), clamp_symmetric64(x, limit)) << x << " " << limit;
      // clamp_symmetric's unsigned range test equals the two compares for every limit >= 0.
      const std::int32_t x32 = saturate_reference(x);
      ASSERT_EQ(clamp_symmetric(x32, limit), clamp_reference(x32, limit)) << x32 << " " << limit;
    }
  };
  for (const std::int64_t x : edges) {
    for (std::int64_t d = -2; d <= 2; ++d)
      check(x + (d > 0 && x > std::numeric_limits<std::int64_t>::max() - d   ? 0
                 : d < 0 && x < std::numeric_limits<std::int64_t>::min() - d ? 0
                                                                             : d));
  }
  for (int i = 0; i < 200000; ++i) {
    const auto x = static_cast<std::int64_t>(rng());
    check(x >> (i % 40));  // every magnitude, most of them near the int32 range
  }
  // Every shift from_double can choose, both signs, with random and extreme inputs.
  std::uniform_int_distribution<std::int32_t> any(kQ31Min, kQ31Max);
  for (int e = -60; e <= 29; ++e) {
    for (const double sign : {1.0, -1.0}) {
      const Gain g = Gain::from_double(sign * std::ldexp(1.37, e));
      for (const std::int32_t x : {0, 1, -1, kQ31Max, kQ31Min, 65536, -65536})
        ASSERT_EQ(g.apply(x), apply_reference(g, x)) << e << " " << x;
      for (int i = 0; i < 2000; ++i) {
        const std::int32_t x = any(rng);
        ASSERT_EQ(g.apply(x), apply_reference(g, x)) << e << " " << x;
      }
    }
  }
  const Gain zero{};
  EXPECT_EQ(zero.apply(kQ31Max), 0);
  // round_shift16 (the duty's Q31 -> Q15) against round_shift on 64 bits.
  for (const std::int32_t x : {0, 1, -1, 32767, 32768, -32768, -32769, 98304, -98304, kQ31Max,
                               kQ31Min, kQ31Max - 32768, kQ31Min + 32767}) {
    ASSERT_EQ(round_shift16(x), round_shift(x, 16)) << x;
  }
  for (int i = 0; i < 200000; ++i) {
    const auto x = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()));
    ASSERT_EQ(round_shift16(x), round_shift(x, 16)) << x;
  }
}

TEST(Fixed, ScaleQ31OnWideValues) {
  std::mt19937_64 rng(10);
  std::uniform_int_distribution<std::int64_t> v(-(std::int64_t{1} << 60), std::int64_t{1} << 60);
  std::uniform_int_distribution<std::int32_t> f(kQ31Min, kQ31Max);
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t x = v(rng);
    const std::int32_t q = f(rng);
    const long double exact = static_cast<long double>(x) * q / 2147483648.0L;
    const long double got = static_cast<long double>(scale_q31(x, q));
    ASSERT_LE(std::fabs(static_cast<double>(got - exact)), 1.0) << x << " " << q;
  }
}

}  // namespace
}  // namespace vergence::fw
