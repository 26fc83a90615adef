// Fuzz target for the link's parsers of outside input: candump -L lines and logs, stream
// captures, recorded frames (a recording's /headlink/frames through FrameDecoder, and through
// robot::HeadStatusTracker, which makes /head/status of them), parameter
// YAML files, and message decoding for display. Nothing may crash, hang or
// trip a sanitizer; bad input only ever yields an error.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "vergence/link/decode.hpp"
#include "vergence/link/params.hpp"
#include "vergence/robot/head_status.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
  (void)vergence::link::parse_candump_line(text, error);
  std::size_t messages = 0;
  const auto sink = [&](const vergence::link::DecodedMessage& m) {
    ++messages;
    (void)vergence::link::describe_message(m.message_id, m.payload);
  };
  {
    std::istringstream in{text};
    (void)vergence::link::decode_candump_log(in, sink);
  }
  {
    std::istringstream in{text};
    (void)vergence::link::decode_stream_capture(in, sink);
  }
  {
    // The input as recorded frames: [flags][can id, 4 bytes LE][length][bytes] ..., flags bit 0
    // the direction, bits 1-2 the transport kind, bit 3 an extended identifier; the host time
    // advancing 1 ms a frame.
    vergence::link::FrameDecoder decoder{sink};
    vergence::robot::HeadStatusTracker status;
    std::size_t at = 0;
    std::int64_t t_us = 0;
    while (at + 6 <= size) {
      vergence::transport::WireFrame f;
      const std::uint8_t flags = data[at];
      f.direction = (flags & 1U) != 0 ? vergence::transport::WireFrame::Direction::received
                                      : vergence::transport::WireFrame::Direction::sent;
      f.kind = static_cast<vergence::transport::WireFrame::Kind>((flags >> 1U) & 3U);
      f.can_extended = (flags & 8U) != 0;
      f.can_id = static_cast<std::uint32_t>(data[at + 1]) |
                 static_cast<std::uint32_t>(data[at + 2]) << 8U |
                 static_cast<std::uint32_t>(data[at + 3]) << 16U |
                 static_cast<std::uint32_t>(data[at + 4]) << 24U;
      const std::size_t n = std::min<std::size_t>(data[at + 5], size - at - 6);
      f.bytes = {data + at + 6, n};
      f.host_time = vergence::transport::SteadyClock::time_point{std::chrono::microseconds{t_us}};
      t_us += 1000;
      decoder.push(f);
      (void)status.push(f, vergence::topics::Time::from_seconds(static_cast<double>(t_us) * 1e-6));
      at += 6 + n;
    }
    (void)decoder.summary();
  }
  if (size > 0) (void)vergence::link::describe_message(data[0], {data + 1, size - 1});
  try {
    (void)vergence::link::params_from_yaml(text, "fuzz.yaml");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
