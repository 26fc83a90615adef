// Angles: the one wrap to (−π, π] that every host library uses.
#pragma once

#include <cmath>
#include <numbers>

namespace vergence::common {

/// `angle_rad` wrapped to (−π, π]. Exact: std::remainder subtracts the nearest multiple of 2π
/// without rounding, so a wrapped angle is the same value whatever its size. A non-finite angle
/// is returned as it is.
inline double wrap_angle(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double a = std::remainder(angle_rad, kTwoPi);  // [−π, π]
  return a <= -std::numbers::pi ? a + kTwoPi : a;
}

}  // namespace vergence::common
