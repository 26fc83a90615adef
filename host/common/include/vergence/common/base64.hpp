// Base64 (RFC 4648, with padding), for images embedded in the HTML reports as data: URIs.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace vergence::common {

inline std::string base64(std::string_view bytes) {
  static constexpr std::string_view k =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto byte = [&](std::size_t i) -> unsigned {
    return i < bytes.size() ? static_cast<unsigned char>(bytes[i]) : 0U;
  };
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned n = (byte(i) << 16U) | (byte(i + 1) << 8U) | byte(i + 2);
    out += k[(n >> 18U) & 63U];
    out += k[(n >> 12U) & 63U];
    out += i + 1 < bytes.size() ? k[(n >> 6U) & 63U] : '=';
    out += i + 2 < bytes.size() ? k[n & 63U] : '=';
  }
  return out;
}

}  // namespace vergence::common
