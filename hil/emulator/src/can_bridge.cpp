#include "vergence/emulator/can_bridge.hpp"

#include <chrono>

namespace vergence::emulator {

CanBridge::CanBridge(transport::FrameTransport& transport, InProcessLink& link,
                     std::uint8_t node_id)
    : link_(link),
      channel_(transport::make_can_channel(transport, transport::ChannelOptions{node_id, false})) {}

void CanBridge::pump() {
  transport::ReceivedMessage m;
  for (int k = 0; k < 64; ++k) {
    if (channel_->receive(m, transport::Duration::zero()) != transport::IoStatus::ok) break;
    ++messages_in_;
    link_.host_send(m.message_id, m.payload);
  }
  while (auto out = link_.host_receive()) {
    const transport::IoStatus s = channel_->send(
        out->message_id, out->payload, headlink::kHostNodeId, std::chrono::milliseconds(5));
    if (s == transport::IoStatus::ok) {
      ++messages_out_;
    } else {
      ++write_failures_;
    }
  }
}

}  // namespace vergence::emulator
