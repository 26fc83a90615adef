#include "vergence/emulator/stream_bridge.hpp"

#include <array>

namespace vergence::emulator {

StreamBridge::StreamBridge(transport::StreamTransport& transport, InProcessLink& link,
                           std::uint8_t node_id)
    : transport_(transport), link_(link), node_id_(node_id) {}

void StreamBridge::pump(std::uint64_t now_us) {
  std::array<std::uint8_t, 4096> buffer{};
  for (int reads = 0; reads < 16; ++reads) {
    const transport::IoResult r = transport_.read(buffer, transport::Duration::zero());
    if (r.status != transport::IoStatus::ok || r.bytes == 0) break;
    deframer_.push(std::span<const std::uint8_t>(buffer.data(), r.bytes), now_us,
                   [&](const headlink::Envelope& frame) {
                     ++frames_in_;
                     link_.host_send(frame.message_id, frame.payload);
                   });
  }
  std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
  while (auto m = link_.host_receive()) {
    const auto n = headlink::stream::encode_frame(m->message_id, node_id_, headlink::kHostNodeId,
                                                  m->payload, out);
    if (!n.ok()) {
      ++write_failures_;
      continue;
    }
    const transport::IoResult w = transport_.write(
        std::span<const std::uint8_t>(out.data(), n.value), std::chrono::milliseconds(5));
    if (w.status != transport::IoStatus::ok) {
      ++write_failures_;
    } else {
      ++frames_out_;
    }
  }
}

}  // namespace vergence::emulator
