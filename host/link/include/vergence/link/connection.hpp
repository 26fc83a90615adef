// Opening the link a user names on the command line: `--can IFACE`, `--usb [VID:PID[:SERIAL]]`
// or `--serial DEV`, as a transport plus the message channel with the right framing.
#pragma once

#include <memory>
#include <string>

#include "vergence/link/channel.hpp"
#include "vergence/link/transport.hpp"

namespace vergence::link {

struct LinkSpec {
  enum class Kind { can, usb, serial };
  Kind kind = Kind::can;
  std::string target;  // interface, selector (may be empty: the default VID:PID) or device path
  int baud = 1'000'000;
  bool promiscuous = false;  // receive traffic between other nodes as well (monitor)
};

struct Connection {
  std::unique_ptr<Transport> transport;
  std::unique_ptr<MessageChannel> channel;
};

// Throws LinkError with what could not be opened and why.
Connection open_connection(const LinkSpec& spec);
std::string describe(const LinkSpec& spec);

}  // namespace vergence::link
