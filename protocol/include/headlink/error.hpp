// The one error type of headlink: every decode, deframe and reassembly step returns one of
// these, and ErrorCounters counts them per kind so that a link's health is visible.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace headlink {

enum class Error : std::uint8_t {
  ok = 0,
  truncated,             ///< fewer bytes than the message (or frame) needs
  too_long,              ///< more bytes than the maximum frame / payload / buffer
  bad_crc,               ///< CRC over a stream frame or a CAN multi-frame transfer failed
  bad_framing,           ///< invalid COBS, a CAN frame without a tail byte, a bad identifier
  unknown_message,       ///< message id not in this catalogue
  out_of_range,          ///< a field value outside its domain (enum, bool, length)
  incompatible_version,  ///< the peer speaks a different protocol major version
  schema_mismatch,       ///< same major.minor, different catalogue (schema hash differs)
  out_of_order,          ///< a CAN frame that does not continue the transfer it belongs to
  duplicate,             ///< a CAN frame or transfer seen already
  timeout,               ///< a CAN transfer abandoned because its frames stopped coming
  incomplete,            ///< a CAN transfer replaced by a new start before it ended
  no_capacity,           ///< every reassembly slot is in use
  wrong_destination,     ///< addressed to another node (counted, not an alarm)
};

inline constexpr std::size_t kErrorKinds = 15;

[[nodiscard]] constexpr std::string_view to_string(Error e) {
  switch (e) {
    case Error::ok:
      return "ok";
    case Error::truncated:
      return "truncated";
    case Error::too_long:
      return "too_long";
    case Error::bad_crc:
      return "bad_crc";
    case Error::bad_framing:
      return "bad_framing";
    case Error::unknown_message:
      return "unknown_message";
    case Error::out_of_range:
      return "out_of_range";
    case Error::incompatible_version:
      return "incompatible_version";
    case Error::schema_mismatch:
      return "schema_mismatch";
    case Error::out_of_order:
      return "out_of_order";
    case Error::duplicate:
      return "duplicate";
    case Error::timeout:
      return "timeout";
    case Error::incomplete:
      return "incomplete";
    case Error::no_capacity:
      return "no_capacity";
    case Error::wrong_destination:
      return "wrong_destination";
  }
  return "invalid_error_code";
}

/// One counter per Error kind (ok counts successes). Saturates instead of wrapping.
struct ErrorCounters {
  std::array<std::uint32_t, kErrorKinds> counts{};

  constexpr void count(Error e) {
    const auto i = static_cast<std::size_t>(e);
    if (i < counts.size() && counts[i] != UINT32_MAX) ++counts[i];
  }
  [[nodiscard]] constexpr std::uint32_t operator[](Error e) const {
    const auto i = static_cast<std::size_t>(e);
    return i < counts.size() ? counts[i] : 0U;
  }
  /// Sum of every kind except ok.
  [[nodiscard]] constexpr std::uint64_t errors() const {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < counts.size(); ++i)
      sum += counts[i];
    return sum;
  }
  constexpr void reset() { counts = {}; }
};

/// A value or an error (a tiny freestanding expected<T, Error>).
template <class T>
struct Result {
  Error error = Error::ok;
  T value{};
  [[nodiscard]] constexpr bool ok() const { return error == Error::ok; }
};

}  // namespace headlink
