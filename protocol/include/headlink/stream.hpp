// headlink over byte streams (USB bulk, UART, pty): COBS-framed packets with a CRC-32,
// delimited by 0x00, with a maximum length and resynchronisation at the next delimiter after
// garbage. The decoder takes one byte at a time (an interrupt or a DMA half-buffer loop).
//
// Frame before COBS:  message_id u8 | source u8 | destination u8 | payload | CRC-32 u32 LE
// The CRC-32 (IEEE) covers the header and the payload. On the wire: COBS(frame) 0x00.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/codec.hpp"
#include "headlink/crc.hpp"
#include "headlink/error.hpp"
#include "headlink/messages.hpp"

namespace headlink::stream {

inline constexpr std::uint8_t kDelimiter = 0x00;
inline constexpr std::size_t kHeaderBytes = 3;
inline constexpr std::size_t kCrcBytes = 4;
/// Largest frame before COBS.
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + kMaxPayloadBytes + kCrcBytes;
/// Largest COBS-encoded frame including its delimiter.
inline constexpr std::size_t kMaxEncodedBytes = kMaxFrameBytes + (kMaxFrameBytes + 253) / 254 + 1;

/// Largest encoded size (delimiter included) of a frame with this payload size.
[[nodiscard]] constexpr std::size_t max_encoded_size(std::size_t payload_size) {
  const std::size_t raw = kHeaderBytes + payload_size + kCrcBytes;
  return raw + raw / 254 + 1 + 1;
}

/// Writes COBS(header | payload | CRC-32) and the delimiter into out. Errors: too_long for a
/// payload over kMaxPayloadBytes or an out buffer that is too small.
[[nodiscard]] constexpr Result<std::size_t> encode_frame(std::uint8_t message_id,
                                                         std::uint8_t source,
                                                         std::uint8_t destination,
                                                         std::span<const std::uint8_t> payload,
                                                         std::span<std::uint8_t> out) {
  if (payload.size() > kMaxPayloadBytes) return {Error::too_long, 0};
  std::array<std::uint8_t, kMaxFrameBytes> raw{};
  raw[0] = message_id;
  raw[1] = source;
  raw[2] = destination;
  for (std::size_t i = 0; i < payload.size(); ++i)
    raw[kHeaderBytes + i] = payload[i];
  const std::size_t body = kHeaderBytes + payload.size();
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(raw.data(), body));
  for (std::size_t i = 0; i < kCrcBytes; ++i) {
    raw[body + i] = static_cast<std::uint8_t>((crc >> (8U * i)) & 0xFFU);
  }
  const std::size_t n = body + kCrcBytes;

  // COBS: each block is a code byte c followed by c-1 non-zero bytes; a zero follows every
  // block whose code is below 0xFF, except the last.
  std::size_t w = 0;
  std::size_t code_at = 0;
  std::uint8_t code = 1;
  auto put = [&](std::size_t at, std::uint8_t b) {
    if (at < out.size()) out[at] = b;
  };
  w = 1;  // room for the first code byte
  for (std::size_t i = 0; i < n; ++i) {
    if (raw[i] == 0) {
      put(code_at, code);
      code_at = w++;
      code = 1;
    } else {
      put(w++, raw[i]);
      ++code;
      if (code == 0xFF) {
        put(code_at, code);
        code_at = w++;
        code = 1;
      }
    }
  }
  put(code_at, code);
  put(w++, kDelimiter);
  if (w > out.size()) return {Error::too_long, 0};
  return {Error::ok, w};
}

template <Message M>
[[nodiscard]] constexpr Result<std::size_t> encode_message(const M& m, std::uint8_t source,
                                                           std::uint8_t destination,
                                                           std::span<std::uint8_t> out) {
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  if (!enc.ok()) return enc;
  return encode_frame(static_cast<std::uint8_t>(M::kInfo.id), source, destination,
                      std::span<const std::uint8_t>(buf.data(), enc.value), out);
}

struct PushResult {
  Error error = Error::ok;  ///< ok while a frame is being received or when one completed
  bool complete = false;    ///< frame holds a checked frame (payload valid until next push)
  Envelope frame{};
};

/// Byte-at-a-time decoder. Garbage, overlong and corrupted frames are reported once, at the
/// delimiter that ends them, and decoding starts afresh after it.
class Deframer {
 public:
  constexpr PushResult push(std::uint8_t byte, std::uint64_t now_us = 0) {
    PushResult r = push_impl(byte, now_us);
    if (r.complete || r.error != Error::ok) counters_.count(r.error);
    return r;
  }

  /// Pushes every byte; calls on_frame(const Envelope&) for each good frame. Returns the
  /// number of frames delivered (errors are in counters()).
  template <class OnFrame>
  constexpr std::size_t push(std::span<const std::uint8_t> bytes, std::uint64_t now_us,
                             OnFrame&& on_frame) {
    std::size_t frames = 0;
    for (const std::uint8_t b : bytes) {
      const PushResult r = push(b, now_us);
      if (r.complete) {
        on_frame(static_cast<const Envelope&>(r.frame));
        ++frames;
      }
    }
    return frames;
  }

  [[nodiscard]] constexpr const ErrorCounters& counters() const { return counters_; }
  constexpr void reset() {
    size_ = 0;
    left_ = 0;
    code_ = 0xFF;
    started_ = false;
    bad_ = Error::ok;
  }

 private:
  constexpr PushResult push_impl(std::uint8_t byte, std::uint64_t now_us) {
    if (byte == kDelimiter) {
      PushResult r = finish(now_us);
      reset();
      return r;
    }
    if (bad_ != Error::ok) return {};  // skip to the next delimiter
    if (!started_) {
      started_ = true;
      start_us_ = now_us;
    }
    if (left_ == 0) {  // a code byte
      if (code_ != 0xFF && !append(0)) return {};
      code_ = byte;
      left_ = static_cast<std::uint8_t>(byte - 1U);
      return {};
    }
    (void)append(byte);
    --left_;
    return {};
  }

  constexpr bool append(std::uint8_t b) {
    if (size_ >= decoded_.size()) {
      bad_ = Error::too_long;
      return false;
    }
    decoded_[size_++] = b;
    return true;
  }

  constexpr PushResult finish(std::uint64_t now_us) {
    if (!started_) return {};  // idle delimiter
    if (bad_ != Error::ok) return {bad_};
    if (left_ != 0) return {Error::bad_framing};  // the last block is short
    if (size_ < kHeaderBytes + kCrcBytes) return {Error::truncated};
    const std::size_t body = size_ - kCrcBytes;
    std::uint32_t expected = 0;
    for (std::size_t i = 0; i < kCrcBytes; ++i) {
      expected |= static_cast<std::uint32_t>(decoded_[body + i]) << (8U * i);
    }
    if (crc32(std::span<const std::uint8_t>(decoded_.data(), body)) != expected) {
      return {Error::bad_crc};
    }
    PushResult r;
    r.complete = true;
    r.frame.message_id = decoded_[0];
    r.frame.source = decoded_[1];
    r.frame.destination = decoded_[2];
    r.frame.timestamp_us = start_us_;
    r.frame.payload =
        std::span<const std::uint8_t>(decoded_.data() + kHeaderBytes, body - kHeaderBytes);
    (void)now_us;
    return r;
  }

  std::array<std::uint8_t, kMaxFrameBytes> decoded_{};
  std::size_t size_ = 0;
  std::uint8_t left_ = 0;
  std::uint8_t code_ = 0xFF;  // 0xFF: no zero is owed before the next block
  bool started_ = false;
  Error bad_ = Error::ok;
  std::uint64_t start_us_ = 0;
  ErrorCounters counters_{};
};

}  // namespace headlink::stream
