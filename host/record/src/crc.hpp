// CRC-32 (ISO-HDLC, the one zlib, PNG and MCAP use), from zlib, over buffers of any size.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <span>

namespace vergence::record::detail {

// crc of the bytes so far, extended by `bytes`; start from 0.
inline std::uint32_t crc32_extend(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  return static_cast<std::uint32_t>(::crc32_z(crc, bytes.data(), bytes.size()));
}

inline std::uint32_t crc32_of(std::span<const std::uint8_t> bytes) {
  return crc32_extend(0, bytes);
}

}  // namespace vergence::record::detail
