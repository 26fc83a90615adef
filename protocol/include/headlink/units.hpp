// Wire units and their conversions, in one place for the firmware and the host.
//
// headlink carries fixed-point integers (messages.hpp, "Wire units"): rotary positions in µrad
// and velocities in µrad/s (compact: mrad/s), the drive axis in µm and µm/s at the wheel
// (compact: mm/s), odometry in µm and µrad, time in µs. The struct members hold those wire
// values; these functions are the only place that scales them to SI units (rad, m, s) and
// back. Freestanding and constexpr: no <cmath>, the rounding is exact (see round_half_away).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>

namespace headlink::units {

/// A µ-unit per SI unit (µrad per rad, µm per m, µs per s).
inline constexpr double kMicro = 1e6;
/// An SI unit per µ-unit, the factor the decoders multiply by.
inline constexpr double kPerMicro = 1e-6;
/// An SI unit per m-unit (the compact velocities: mrad/s, mm/s).
inline constexpr double kPerMilli = 1e-3;
/// The largest magnitude a host command sends in a µ-unit field: ±2100 rad or m, inside i32.
inline constexpr double kMaxCommandMicro = 2.1e9;

/// x rounded to the nearest integer, halves away from zero: std::lround's rule, exactly
/// (x − trunc(x) is exact in binary floating point). |x| below 2^62; NaN is the caller's.
[[nodiscard]] constexpr std::int64_t round_half_away(double x) {
  const auto whole = static_cast<std::int64_t>(x);  // truncates towards zero
  const double fraction = x - static_cast<double>(whole);
  if (fraction >= 0.5) return whole + 1;
  if (fraction <= -0.5) return whole - 1;
  return whole;
}

/// x rounded to the nearest T, saturated at T's ends; NaN → 0. Never fails.
template <class T>
[[nodiscard]] constexpr T saturate(double x) {
  constexpr auto kMax = std::numeric_limits<T>::max();
  constexpr auto kMin = std::numeric_limits<T>::min();
  if (!(x == x)) return 0;
  if (x >= static_cast<double>(kMax)) return kMax;
  if (x <= static_cast<double>(kMin)) return kMin;
  return static_cast<T>(round_half_away(x));
}

// ---- wire → SI ---------------------------------------------------------------------------

/// µrad → rad, µm → m, µrad/s → rad/s, µm/s → m/s, µs → s.
[[nodiscard]] constexpr double from_micro(std::int64_t wire) {
  return static_cast<double>(wire) * kPerMicro;
}
/// mrad/s → rad/s, mm/s → m/s (AxisStates' compact velocities).
[[nodiscard]] constexpr double from_milli(std::int32_t wire) {
  return static_cast<double>(wire) * kPerMilli;
}
[[nodiscard]] constexpr double from_urad(std::int32_t urad) {
  return from_micro(urad);
}
[[nodiscard]] constexpr double from_um(std::int32_t um) {
  return from_micro(um);
}

// ---- SI → wire ---------------------------------------------------------------------------

/// The node's conversion for telemetry: the nearest i32, saturated at its ends; NaN → 0. It
/// never fails: a value out of range is reported as the largest one.
[[nodiscard]] constexpr std::int32_t to_micro_saturated(double si) {
  return saturate<std::int32_t>(si * kMicro);
}
[[nodiscard]] constexpr std::int32_t to_urad(double rad) {
  return to_micro_saturated(rad);
}
[[nodiscard]] constexpr std::int32_t to_um(double m) {
  return to_micro_saturated(m);
}

/// The host's conversion for commands: the nearest wire value, or nothing when the value is
/// not finite or beyond ±kMaxCommandMicro (a command is refused, never clipped).
[[nodiscard]] constexpr std::optional<std::int32_t> to_micro_checked(double si) {
  const double x = si * kMicro;
  if (!(x >= -2.2e9 && x <= 2.2e9)) return std::nullopt;  // NaN and ±inf fail too
  const std::int64_t r = round_half_away(x);
  if (r > static_cast<std::int64_t>(kMaxCommandMicro) ||
      r < -static_cast<std::int64_t>(kMaxCommandMicro))
    return std::nullopt;
  return static_cast<std::int32_t>(r);
}

/// A wire velocity in µ-units/s as the compact m-units/s of AxisStates, saturated to i16.
[[nodiscard]] constexpr std::int16_t micro_to_compact(std::int32_t micro_per_s) {
  return saturate<std::int16_t>(static_cast<double>(micro_per_s) * kPerMilli);
}

static_assert(round_half_away(2.5) == 3 && round_half_away(-2.5) == -3);
static_assert(round_half_away(0.49999999999999994) == 0);
static_assert(to_urad(0.5236) == 523600 && to_urad(-1e9) == -2147483647 - 1);
static_assert(to_micro_checked(2100.0) == 2100000000 && !to_micro_checked(2100.000001));

}  // namespace headlink::units
