#include "vergence/link/discover.hpp"

#include "vergence/transport/channel.hpp"
#include "vergence/transport/socketcan.hpp"

namespace vergence::link {

std::vector<headlink::Hello> probe_can_nodes(const std::string& interface,
                                             transport::Duration listen) {
  auto can = transport::SocketCanTransport::open(interface);
  auto channel = transport::make_can_channel(*can);
  headlink::Hello hello;
  hello.schema_hash = headlink::kSchemaHash;
  hello.node_id = headlink::kHostNodeId;
  channel->send_message(hello, headlink::kNodeBroadcast, std::chrono::milliseconds{100});
  const transport::Deadline deadline{listen};
  std::vector<headlink::Hello> found;
  transport::ReceivedMessage m;
  while (!deadline.expired() &&
         channel->receive(m, deadline.remaining()) == transport::IoStatus::ok) {
    headlink::Hello h{};
    if (m.message_id == static_cast<std::uint8_t>(headlink::MessageId::hello) &&
        headlink::decode(m.payload, h) == headlink::Error::ok)
      found.push_back(h);
  }
  return found;
}

}  // namespace vergence::link
