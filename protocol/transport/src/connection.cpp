#include "vergence/transport/connection.hpp"

#include "vergence/transport/serial.hpp"
#include "vergence/transport/socketcan.hpp"
#include "vergence/transport/usb.hpp"

namespace vergence::transport {

std::string describe(const LinkSpec& spec) {
  switch (spec.kind) {
    case LinkSpec::Kind::can:
      return "CAN interface " + spec.target;
    case LinkSpec::Kind::usb:
      return "USB device " + to_string(parse_usb_selector(spec.target));
    case LinkSpec::Kind::serial:
      return "serial device " + spec.target;
  }
  return "?";
}

Connection open_connection(const LinkSpec& spec) {
  Connection c;
  const ChannelOptions options{headlink::kHostNodeId, spec.promiscuous};
  switch (spec.kind) {
    case LinkSpec::Kind::can: {
      // A CAN bus is shared: listeners (candump) and programs on other nodes are welcome; a
      // second program on the same node is not.
      c.lock = OwnerLock::acquire(can_lock_key(spec.target, spec.node_id),
                                  "can:" + spec.target + " node " + std::to_string(spec.node_id),
                                  "stop it, or talk to another node with --node");
      auto can = SocketCanTransport::open(spec.target);
      c.channel = make_can_channel(*can, options);
      c.transport = std::move(can);
      break;
    }
    case LinkSpec::Kind::usb: {
      auto usb = UsbTransport::open(parse_usb_selector(spec.target));
      c.channel = make_stream_channel(*usb, options);
      c.transport = std::move(usb);
      break;
    }
    case LinkSpec::Kind::serial: {
      auto serial = SerialTransport::open(spec.target, {spec.baud, true});
      c.channel = make_stream_channel(*serial, options);
      c.transport = std::move(serial);
      break;
    }
  }
  return c;
}

}  // namespace vergence::transport
