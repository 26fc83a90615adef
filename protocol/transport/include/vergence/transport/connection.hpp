// Opening the link a user names on the command line: `--can IFACE`, `--usb [VID:PID[:SERIAL]]`
// or `--serial DEV`, as a transport plus the message channel with the right framing.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "headlink/messages.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/owner_lock.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

struct LinkSpec {
  enum class Kind { can, usb, serial };
  Kind kind = Kind::can;
  std::string target;  // interface, selector (may be empty: the default VID:PID) or device path
  int baud = 1'000'000;
  bool promiscuous = false;  // receive traffic between other nodes as well (monitor)
  // The head controller this program talks to. On CAN the owner lock is per node, so two
  // programs may share a bus but not a node; a serial line or a USB device is one node.
  std::uint8_t node_id = headlink::kDefaultHeadNodeId;
};

struct Connection {
  OwnerLock lock;  // CAN: this program's claim on (interface, node); released last
  std::unique_ptr<Transport> transport;
  std::unique_ptr<MessageChannel> channel;
};

// One owner per link: a serial line, a CAN node (interface and node id) or a USB device that
// another program has open is refused with LinkBusyError naming that program (its pid and command
// line). Throws LinkError with what could not be opened and why.
Connection open_connection(const LinkSpec& spec);
std::string describe(const LinkSpec& spec);

}  // namespace vergence::transport
