// Serves the emulated node on a CAN bus (a SocketCAN interface of protocol/transport) with
// headlink's CAN transfers, as the board's bxCAN does: frames addressed to the node (or broadcast)
// are reassembled and handed to the in-process link (where the link faults apply); the node's
// messages go out as transfers from its node id to the host. CAN FD frames are used when the
// interface carries them (MTU 72), classic frames otherwise. Never blocks: pump() does what is
// possible now; frames that cannot be queued within a few milliseconds are counted.
#pragma once

#include <cstdint>
#include <memory>

#include "vergence/emulator/link.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::emulator {

class CanBridge {
 public:
  CanBridge(transport::FrameTransport& transport, InProcessLink& link, std::uint8_t node_id);

  void pump();

  transport::FramingCounters framing_counters() const { return channel_->framing_counters(); }
  std::uint64_t messages_in() const { return messages_in_; }
  std::uint64_t messages_out() const { return messages_out_; }
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  InProcessLink& link_;
  std::unique_ptr<transport::MessageChannel> channel_;
  std::uint64_t messages_in_ = 0;
  std::uint64_t messages_out_ = 0;
  std::uint64_t write_failures_ = 0;
};

}  // namespace vergence::emulator
