// Checks for numeric command-line options. CLI11's own (Range, PositiveNumber) let NaN through
// (every comparison with NaN is false), print their bounds with 17 significant digits (or 300
// for a double's limits), and its unsigned conversion wraps "-1" to 2^64-1. These parse the
// option's text strictly and refuse NaN, infinity, a sign where none belongs, overflow and
// trailing junk, naming the option: "--duration: must be a finite number > 0, got 'nan'".
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

namespace vergence::app {

namespace detail {

inline std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The whole text as a finite double, or nothing.
inline std::optional<double> parse_finite(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The whole text as an unsigned decimal integer of at most `max`, or nothing.
inline std::optional<std::uint64_t> parse_unsigned(const std::string& text, std::uint64_t max) {
  if (text.empty() || text.size() > 20) return std::nullopt;
  std::uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    const auto digit = static_cast<std::uint64_t>(c - '0');
    if (v > (max - digit) / 10) return std::nullopt;
    v = v * 10 + digit;
  }
  return v;
}

}  // namespace detail

// A finite number in [lo, hi] (either bound may be left open with ±infinity). --help shows the
// bounds after the type (FLOAT:[0, 60], FLOAT:>=0).
inline CLI::Validator finite_number(double lo = -std::numeric_limits<double>::infinity(),
                                    double hi = std::numeric_limits<double>::infinity()) {
  std::string bounds;
  if (std::isfinite(lo) && std::isfinite(hi)) {
    bounds = "[" + detail::short_number(lo) + ", " + detail::short_number(hi) + "]";
  } else if (std::isfinite(lo)) {
    bounds = ">=" + detail::short_number(lo);
  } else if (std::isfinite(hi)) {
    bounds = "<=" + detail::short_number(hi);
  }
  std::string what = "a finite number";
  if (!bounds.empty()) what += (bounds[0] == '[' ? " in " : " ") + bounds;
  return CLI::Validator{[lo, hi, what](std::string& text) -> std::string {
                          const auto v = detail::parse_finite(text);
                          if (!v || *v < lo || *v > hi)
                            return "must be " + what + ", got '" + text + "'";
                          return {};
                        },
                        bounds.empty() ? std::string{"FINITE"} : bounds};
}

// A finite number > 0.
inline CLI::Validator positive_number() {
  return CLI::Validator{[](std::string& text) -> std::string {
                          const auto v = detail::parse_finite(text);
                          if (!v || !(*v > 0))
                            return "must be a finite number >0, got '" + text + "'";
                          return {};
                        },
                        ">0"};
}

// A finite number >= 0.
inline CLI::Validator non_negative_number() {
  return finite_number(0.0);
}

// An unsigned decimal integer in [lo, hi]: no sign, no exponent, no overflow.
inline CLI::Validator unsigned_integer(
    std::uint64_t lo = 0, std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
  const bool bounded = lo != 0 || hi != std::numeric_limits<std::uint64_t>::max();
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const std::string what = "an integer in " + range;
  return CLI::Validator{[lo, hi, what](std::string& text) -> std::string {
                          const auto v = detail::parse_unsigned(text, hi);
                          if (!v || *v < lo) return "must be " + what + ", got '" + text + "'";
                          return {};
                        },
                        bounded ? range : std::string{"UINT"}};
}

}  // namespace vergence::app
