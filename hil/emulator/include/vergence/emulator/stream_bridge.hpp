// Serves the emulated node on a byte-stream transport of protocol/transport (a pty, a serial line,
// the FunctionFS device side of a USB gadget) with headlink's stream framing (COBS + CRC-32): bytes
// from the host are deframed and handed to the in-process link (where the link faults apply),
// and the node's messages are framed and written out. Never blocks: pump() does what is
// possible now. Frames that fail their CRC or framing are counted by the deframer, writes that
// do not complete are counted as write_failures.
#pragma once

#include <cstdint>

#include "headlink/stream.hpp"
#include "vergence/emulator/link.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::emulator {

class StreamBridge {
 public:
  StreamBridge(transport::StreamTransport& transport, InProcessLink& link, std::uint8_t node_id);

  void pump(std::uint64_t now_us);

  const headlink::ErrorCounters& deframe_counters() const { return deframer_.counters(); }
  std::uint64_t frames_in() const { return frames_in_; }
  std::uint64_t frames_out() const { return frames_out_; }
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  transport::StreamTransport& transport_;
  InProcessLink& link_;
  std::uint8_t node_id_;
  headlink::stream::Deframer deframer_;
  std::uint64_t frames_in_ = 0;
  std::uint64_t frames_out_ = 0;
  std::uint64_t write_failures_ = 0;
};

}  // namespace vergence::emulator
