// Readable headlink: messages as text and JSON, and decoding of captures — a `candump -L` log
// of a CAN bus (frames reassembled into transfers), a raw stream capture (COBS frames), or the
// frames a recording holds (transport::WireFrame, both directions with the host's times) — for
// `vergence head decode` and `vergence head monitor`.
#pragma once

#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "headlink/error.hpp"
#include "headlink/messages.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::link {

// "AxisStates timestamp_us=1200 seq=4 position=[0,10,...] ..." (wire values and units), or
// "unknown message 0x7E (3 bytes)" / "Hello: decode error truncated (5 bytes)".
std::string describe_message(std::uint8_t message_id, std::span<const std::uint8_t> payload);
// {"message": "AxisStates", "fields": {...}} or {"message_id": 126, "error": "..."}.
nlohmann::json message_json(std::uint8_t message_id, std::span<const std::uint8_t> payload);

// One line of `candump -L`: "(1702569600.123456) vcan0 12345678#11223344" (classic) or
// "... 12345678##1AABB" (FD, the digit after ## is the flags nibble).
struct CandumpRecord {
  double time_s = 0;
  std::string interface;
  transport::CanFrame frame;
};
// Parses one line; on failure returns nullopt and sets `error` to what was wrong.
std::optional<CandumpRecord> parse_candump_line(const std::string& line, std::string& error);

struct DecodedMessage {
  double time_s = 0;  // capture time of the first frame/byte (candump), or 0 for a byte stream
  std::uint8_t message_id = 0;
  std::uint8_t source = 0;
  std::uint8_t destination = 0;
  std::vector<std::uint8_t> payload;
  // Recorded frames only: whether the host sent it ("tx") or received it ("rx").
  std::optional<transport::WireFrame::Direction> direction;
};

struct DecodeSummary {
  std::size_t lines = 0;           // candump lines read
  std::size_t bad_lines = 0;       // lines that were not candump -L records
  std::size_t frames = 0;          // CAN frames (candump) or bytes (stream) consumed
  std::size_t messages = 0;        // complete messages delivered
  headlink::ErrorCounters errors;  // framing errors by kind
  std::string first_bad_line;      // "line 3: ..." for the first bad line
};

// "(12.000100) 10->1 AxisStates ..." — one message of a capture, as `vergence head decode`
// prints it (without the time for a byte stream, which has none; with "rx " or "tx " before
// the addresses for a recorded frame); and as a JSON object with its source, destination,
// (candump, recording) time_s and (recording) direction "rx" or "tx".
std::string describe_decoded(const DecodedMessage& m, bool with_time);
nlohmann::json decoded_json(const DecodedMessage& m, bool with_time);

// "head controller node 10 on pty:/dev/pts/3\n  firmware 1.2.3, board 1, headlink 2.1 (schema
// 1234abcd), boot #7\n": a node's Hello, where it was found.
std::string describe_node(const headlink::Hello& hello, const std::string& where);

// The names of the active faults of a NodeStatus ("watchdog_expired, overcurrent"), "none".
std::string active_faults_text(std::uint32_t active_faults);

using MessageSink = std::function<void(const DecodedMessage&)>;

// Decodes a `candump -L` log: every source and destination (a bus monitor).
DecodeSummary decode_candump_log(std::istream& in, const MessageSink& sink);
// Decodes a raw capture of a headlink byte stream (USB bulk or serial).
DecodeSummary decode_stream_capture(std::istream& in, const MessageSink& sink);

// Decodes recorded frames (a recording's /headlink/frames), one at a time in the order they
// crossed the link: CAN frames are reassembled into transfers (as a candump log is) and stream
// frames deframed (as a stream capture is), each direction on its own; a message's time_s is
// the host time of its first frame, its direction the frame's. summary(): frames pushed,
// messages delivered and the framing errors of both directions.
class FrameDecoder {
 public:
  explicit FrameDecoder(MessageSink sink);
  FrameDecoder(const FrameDecoder&) = delete;
  FrameDecoder& operator=(const FrameDecoder&) = delete;
  ~FrameDecoder();
  void push(const transport::WireFrame& frame);
  DecodeSummary summary() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vergence::link
