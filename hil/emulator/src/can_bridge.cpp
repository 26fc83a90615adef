#include "vergence/emulator/can_bridge.hpp"

#include <chrono>

namespace vergence::emulator {

CanBridge::CanBridge(link::FrameTransport& transport, InProcessLink& link, std::uint8_t node_id)
    : link_(link),
      channel_(link::make_can_channel(transport, link::ChannelOptions{node_id, false})) {}

void CanBridge::pump() {
  link::ReceivedMessage m;
  for (int k = 0; k < 64; ++k) {
    if (channel_->receive(m, link::Duration::zero()) != link::IoStatus::ok) break;
    ++messages_in_;
    link_.host_send(m.message_id, m.payload);
  }
  while (auto out = link_.host_receive()) {
    const link::IoStatus s = channel_->send(out->message_id, out->payload, headlink::kHostNodeId,
                                            std::chrono::milliseconds(5));
    if (s == link::IoStatus::ok) {
      ++messages_out_;
    } else {
      ++write_failures_;
    }
  }
}

}  // namespace vergence::emulator
