// Fixed-point arithmetic for the servo tick: Q16.16 and Q1.31 (int32), Q32.32 (int64), binary
// angles, rounding shifts, saturation, division, sin/cos and a reciprocal.
//
// Conventions
//   * QM.N: a signed value x stored as round(x · 2^N). Q16.16 spans ±32768 with 1.5e-5
//     resolution; Q1.31 spans [-1, 1) with 4.7e-10 resolution; Q32.32 (int64) spans ±2^31.
//   * Binary angle (BAM32): a uint32 where 2^32 is one full turn; wraps for free.
//   * Rounding shifts round half up (add 2^(s-1), then shift arithmetically): the error of one
//     rounding is in [-1/2, +1/2) LSB, unbiased except for exact ties.
//   * Saturating operations clamp to the int32 range instead of wrapping.
//
// Error bounds (checked against double in tests/firmware/core/fixed_test.cpp):
//   mul_q16, mul_q31, div_q16:  ≤ 0.5 LSB of the result (exact rounding).
//   sin_cos_bam:                ≤ 2e-9 absolute (about 4 LSB of Q1.31) over the whole circle.
//   reciprocal_q30 (x in [0.5, 1]): ≤ 2e-9 relative.
//
// Everything used by the servo tick is `always_inline`: at -Os GCC would otherwise keep these
// helpers out of line and pay a call per use.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#if defined(__ARM_FEATURE_DSP)
#include <arm_acle.h>
#endif

#define VERGENCE_FW_HOT inline __attribute__((always_inline))

namespace vergence::fw {

inline constexpr std::int32_t kQ16One = 1 << 16;
inline constexpr std::int32_t kQ31Max = std::numeric_limits<std::int32_t>::max();
inline constexpr std::int32_t kQ31Min = std::numeric_limits<std::int32_t>::min();

/// Clamps a 64-bit value to the int32 range.
VERGENCE_FW_HOT constexpr std::int32_t saturate_i32(std::int64_t x) {
  // x fits when its high word is the sign extension of its low word: one compare of two
  // registers on a 32-bit core, where two 64-bit range compares take six instructions.
  const auto lo = static_cast<std::int32_t>(x);
  if (static_cast<std::int32_t>(x >> 32) == (lo >> 31)) return lo;
  return x < 0 ? kQ31Min : kQ31Max;
}

/// Clamps x to [-limit, +limit] (0 <= limit).
VERGENCE_FW_HOT constexpr std::int32_t clamp_symmetric(std::int32_t x, std::int32_t limit) {
  // The same answers as `x > limit ? limit : x < -limit ? -limit : x` for every x and every
  // limit >= 0. Inside the range (almost always) it is one unsigned compare and no jump:
  // x + limit lies in [0, 2·limit] exactly when -limit <= x <= limit (as for the encoder
  // jump; 2·limit < 2^32).
  const auto ulimit = static_cast<std::uint32_t>(limit);
  if (static_cast<std::uint32_t>(x) + ulimit <= 2u * ulimit) [[likely]]
    return x;
  return x < 0 ? -limit : limit;
}
VERGENCE_FW_HOT constexpr std::int64_t clamp_symmetric64(std::int64_t x, std::int64_t limit) {
  if (x > limit) return limit;
  if (x < -limit) return -limit;
  return x;
}
/// Clamps a 64-bit x to [-limit, +limit] for an int32 limit >= 0: the same result as
/// clamp_symmetric64, with 32-bit compares (saturating first cannot change it, since the
/// limit lies inside the int32 range).
VERGENCE_FW_HOT constexpr std::int32_t clamp_symmetric_i32(std::int64_t x, std::int32_t limit) {
  return clamp_symmetric(saturate_i32(x), limit);
}

/// x / 2^shift rounded half up, for shift in [1, 62].
VERGENCE_FW_HOT constexpr std::int64_t round_shift(std::int64_t x, unsigned shift) {
  return (x + (std::int64_t{1} << (shift - 1))) >> shift;
}

/// round_shift(x, 16) for an int32 x in 32-bit arithmetic (x + 2^15 could overflow there):
/// floor(x / 2^16) plus bit 15 of x, which is the half being rounded up.
VERGENCE_FW_HOT constexpr std::int32_t round_shift16(std::int32_t x) {
  return (x >> 16) + ((x >> 15) & 1);
}

/// Saturating int32 addition. On a core with the DSP extension (Cortex-M4) it is one QADD,
/// which computes exactly this.
VERGENCE_FW_HOT constexpr std::int32_t add_sat(std::int32_t a, std::int32_t b) {
#if defined(__ARM_FEATURE_DSP)
  if (!std::is_constant_evaluated()) return __qadd(a, b);
#endif
  return saturate_i32(std::int64_t{a} + b);
}

/// Saturating int32 subtraction (one QSUB with the DSP extension).
VERGENCE_FW_HOT constexpr std::int32_t sub_sat(std::int32_t a, std::int32_t b) {
#if defined(__ARM_FEATURE_DSP)
  if (!std::is_constant_evaluated()) return __qsub(a, b);
#endif
  return saturate_i32(std::int64_t{a} - b);
}

/// Q16.16 × Q16.16 → Q16.16, rounded and saturated.
VERGENCE_FW_HOT constexpr std::int32_t mul_q16(std::int32_t a, std::int32_t b) {
  return saturate_i32(round_shift(std::int64_t{a} * b, 16));
}

/// Q1.31 × Q1.31 → Q1.31, rounded and saturated (-1 × -1 saturates to just below 1).
VERGENCE_FW_HOT constexpr std::int32_t mul_q31(std::int32_t a, std::int32_t b) {
  return saturate_i32(round_shift(std::int64_t{a} * b, 31));
}

/// Any fixed-point value × Q1.31 (a scale factor in [-1, 1)) → same format as x, rounded.
VERGENCE_FW_HOT constexpr std::int64_t scale_q31(std::int64_t x, std::int32_t factor_q31) {
  // Split x so the 64×32 product cannot overflow: x = hi·2^32 + lo.
  const std::int64_t hi = x >> 32;
  const auto lo = static_cast<std::uint32_t>(x & 0xffffffff);
  return hi * factor_q31 * 2 + round_shift(static_cast<std::int64_t>(lo) * factor_q31, 31);
}

/// Q16.16 / Q16.16 → Q16.16, rounded to nearest and saturated; division by zero saturates
/// towards the sign of a (0/0 = 0). Uses a 64-bit division: main loop only, not the tick.
constexpr std::int32_t div_q16(std::int32_t a, std::int32_t b) {
  if (b == 0) return a > 0 ? kQ31Max : (a < 0 ? kQ31Min : 0);
  std::int64_t num = std::int64_t{a} * kQ16One;
  const std::int64_t den = b;
  // Round half away from zero: C++ division truncates towards zero, so move the dividend
  // half a divisor away from zero first.
  const std::int64_t half = (den < 0 ? -den : den) / 2;
  num += num < 0 ? -half : half;
  return saturate_i32(num / den);
}

/// A gain as a 32-bit mantissa and a shift: y = x · mantissa / 2^shift. Built in the main
/// loop from a double (from_double picks the largest shift that keeps the mantissa below 2^30,
/// so the gain's relative precision is about 2^-29); applied in the tick.
///
/// apply() is the tick's form: one 32×32→64 multiply-accumulate (SMLAL) with the rounding
/// bias, then the high word shifted by shift - 32. For gains below 0.25 (shift ≥ 32) the result
/// is exactly rounded; for larger gains the result's last 32 - shift bits are zero (a
/// granularity of 2^(32 - shift) output LSB). apply_exact() rounds exactly for any shift but
/// costs a variable 64-bit shift: for the slow paths.
struct Gain {
  std::int32_t mantissa = 0;
  std::uint8_t shift = 32;
  std::int64_t bias = 0;   ///< rounding bias added to the product
  std::uint8_t right = 0;  ///< shift - 32 when shift >= 32, else 0
  std::int32_t scale = 1;  ///< 2^(32 - shift) when shift < 32, else 1

  static Gain from_double(double value) {
    Gain g;
    if (!(value == value) || value == 0.0) return g;  // NaN or zero -> zero gain
    const double magnitude = value < 0.0 ? -value : value;
    int shift = 62;
    // Largest shift for which |value|·2^shift still fits in 2^30 (headroom for rounding).
    // At least 2: apply() multiplies by scale = 2^(32 - shift) in an int32, and 2^31 (shift
    // 1) would wrap to -2^31 and flip the sign of every gain above 2^28.
    while (shift > 2 && magnitude * static_cast<double>(std::int64_t{1} << shift) > 1073741823.0) {
      --shift;
    }
    const double scaled = value * static_cast<double>(std::int64_t{1} << shift);
    const double rounded = scaled < 0.0 ? scaled - 0.5 : scaled + 0.5;
    if (rounded > 2147483647.0 || rounded < -2147483647.0) {
      g.mantissa = value < 0.0 ? -kQ31Max : kQ31Max;  // beyond the representable range
    } else {
      g.mantissa = static_cast<std::int32_t>(rounded);
    }
    g.shift = static_cast<std::uint8_t>(shift);
    g.bias = std::int64_t{1} << (shift >= 32 ? shift - 1 : 31);
    g.right = static_cast<std::uint8_t>(shift >= 32 ? shift - 32 : 0);
    g.scale = shift >= 32 ? 1 : static_cast<std::int32_t>(std::int64_t{1} << (32 - shift));
    return g;
  }
  double to_double() const {
    return static_cast<double>(mantissa) / static_cast<double>(std::int64_t{1} << shift);
  }
  /// x · gain for the tick (see above). Branch-free: one of right and scale is neutral (the
  /// high word shifted right for shift >= 32, multiplied up for shift < 32), so the two
  /// cases are one SMLAL, one ASR and one SMULL.
  VERGENCE_FW_HOT std::int64_t apply(std::int32_t x) const {
    const std::int64_t p = std::int64_t{x} * mantissa + bias;
    const auto hi = static_cast<std::int32_t>(p >> 32);
    return std::int64_t{hi >> right} * scale;
  }
  /// x · gain, exactly rounded for every shift (slow paths).
  std::int64_t apply_exact(std::int32_t x) const {
    return round_shift(std::int64_t{x} * mantissa, shift);
  }
  bool is_zero() const { return mantissa == 0; }
};

/// Result of sin_cos_bam: both in Q1.31 (saturated to ±(2^31 - 1)).
struct SinCos {
  std::int32_t sin_q31 = 0;
  std::int32_t cos_q31 = 0;
};

namespace detail {
// Q31 product of two non-negative values in [0, 1] (1.0 = 2^31 fits a uint32), rounded.
VERGENCE_FW_HOT constexpr std::uint32_t mulq31_u(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::uint32_t>((std::uint64_t{a} * b + (1ull << 30)) >> 31);
}
// The same product with b given doubled (b2 = 2b, so b < 2^31): (a·b + 2^30) >> 31 equals
// (a·b2 + 2^31) >> 32, the high word of one UMULL plus the rounding carry, where the form
// above also has to shift the 64-bit sum and join its words.
VERGENCE_FW_HOT constexpr std::uint32_t mulq31_u2(std::uint32_t a, std::uint32_t b2) {
  return static_cast<std::uint32_t>((std::uint64_t{a} * b2 + (1ull << 31)) >> 32);
}
// round(2^31 / n): the Taylor coefficients' divisions become multiplications (a 64-bit
// division by a constant would be a library call on a 32-bit core).
constexpr std::uint32_t inv_q31(std::uint32_t n) {
  return static_cast<std::uint32_t>(((1ull << 31) + n / 2) / n);
}
// 2·round(2^31 / n), the doubled operand for mulq31_u2 (n >= 2, so it fits a uint32).
constexpr std::uint32_t inv_q31_doubled(std::uint32_t n) {
  return 2u * inv_q31(n);
}
inline constexpr std::uint32_t kOneQ31u = 1u << 31;
// One Horner step: 1 - x2/n · t, i.e. 1 - mulq31_u(mulq31_u(x2, 1/n), t). The inner product
// is below 2^30, so it can be doubled for the outer one.
VERGENCE_FW_HOT constexpr std::uint32_t horner(std::uint32_t x2, std::uint32_t t,
                                               std::uint32_t inv_n_doubled) {
  return kOneQ31u - mulq31_u2(t, 2u * mulq31_u2(x2, inv_n_doubled));
}
// sin and cos of x in [0, π/4], x in Q31, results in Q31 (cos(0) = 2^31 fits a uint32).
// Taylor series to x^11 (sin) and x^10 (cos): truncation < 1e-11 and < 1.2e-10 on [0, π/4].
VERGENCE_FW_HOT constexpr void sin_cos_octant(std::uint32_t x, std::uint32_t& s, std::uint32_t& c) {
  const std::uint32_t x_doubled = 2u * x;  // x < 2^31 (π/4 in Q31)
  const std::uint32_t x2 = mulq31_u2(x, x_doubled);
  // sin x = x(1 - x²/6(1 - x²/20(1 - x²/42(1 - x²/72(1 - x²/110))))).
  std::uint32_t t = kOneQ31u - mulq31_u2(x2, inv_q31_doubled(110));
  t = horner(x2, t, inv_q31_doubled(72));
  t = horner(x2, t, inv_q31_doubled(42));
  t = horner(x2, t, inv_q31_doubled(20));
  t = horner(x2, t, inv_q31_doubled(6));
  s = mulq31_u2(t, x_doubled);
  // cos x = 1 - x²/2(1 - x²/12(1 - x²/30(1 - x²/56(1 - x²/90)))).
  std::uint32_t u = kOneQ31u - mulq31_u2(x2, inv_q31_doubled(90));
  u = horner(x2, u, inv_q31_doubled(56));
  u = horner(x2, u, inv_q31_doubled(30));
  u = horner(x2, u, inv_q31_doubled(12));
  c = horner(x2, u, inv_q31_doubled(2));
}
VERGENCE_FW_HOT constexpr std::int32_t to_q31_sat(std::uint32_t x) {
  return x >= kOneQ31u ? kQ31Max : static_cast<std::int32_t>(x);
}
}  // namespace detail

/// sin and cos of a binary angle (2^32 = 2π), in Q1.31. Constant time: octant reduction and
/// two short polynomials, about twenty 32×32→64 multiplications.
VERGENCE_FW_HOT constexpr SinCos sin_cos_bam(std::uint32_t angle) {
  const std::uint32_t octant = angle >> 29;
  std::uint32_t f = angle & ((1u << 29) - 1);  // angle within the octant, 2^29 = π/4
  if (octant & 1u) f = (1u << 29) - f;         // odd octants run backwards
  // x (Q31 radians) = f · 2π / 2^32 · 2^31 = f · π; π in Q30 is 3373259426.
  const auto x =
      static_cast<std::uint32_t>((std::uint64_t{f} * 3373259426ull + (1ull << 29)) >> 30);
  std::uint32_t s = 0, c = 0;
  detail::sin_cos_octant(x, s, c);
  const std::int32_t sq = detail::to_q31_sat(s), cq = detail::to_q31_sat(c);
  switch (octant) {
    case 0:
      return {sq, cq};
    case 1:
      return {cq, sq};
    case 2:
      return {cq, -sq};
    case 3:
      return {sq, -cq};
    case 4:
      return {-sq, -cq};
    case 5:
      return {-cq, -sq};
    case 6:
      return {-cq, sq};
    default:
      return {-sq, cq};
  }
}

/// Radians (double) to a binary angle; for configuration and tests, not the tick.
inline std::uint32_t bam_from_rad(double rad) {
  constexpr double kTurn = 6.283185307179586476925286766559;
  double turns = rad / kTurn;
  turns -= static_cast<double>(static_cast<std::int64_t>(turns));  // keep the fraction
  if (turns < 0.0) turns += 1.0;
  const double scaled = turns * 4294967296.0 + 0.5;
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(scaled) & 0xffffffffull);
}

/// 1/x for x in Q1.31 within [0.5, 1] (i.e. 2^30..2^31-1), result in Q2.30 within [1, 2].
/// Newton-Raphson from the linear minimax start 48/17 - 32/17·x (error ≤ 1/17), three
/// iterations y ← y(2 - x·y): relative error ≤ (1/17)^8 plus rounding, ≤ 2e-9.
/// Every intermediate fits a uint32 for x in [0.5, 1] (y in [1, 2] in Q30, x·y near 1), so
/// the state is 32-bit and each product one UMULL/UMLAL (checked equal to the same recurrence
/// on uint64 state for every x in [2^30 - 2^16, 2^31], offline).
VERGENCE_FW_HOT constexpr std::uint32_t reciprocal_q30(std::uint32_t x) {
  // 48/17 in Q30 = 3031741621, 32/17 in Q31 = 4042322161 (the product with x is Q62 → Q30).
  std::uint32_t y =
      3031741621u - static_cast<std::uint32_t>((std::uint64_t{4042322161u} * x) >> 32);
  for (int i = 0; i < 3; ++i) {
    const auto xy = static_cast<std::uint32_t>((std::uint64_t{x} * y) >> 31);  // Q30
    const std::uint32_t two_minus = (2u << 30) - xy;
    y = static_cast<std::uint32_t>((std::uint64_t{y} * two_minus + (1u << 29)) >> 30);
  }
  return y;
}

}  // namespace vergence::fw
