// How a command reaches the head controller: the `--can IFACE | --usb [VID:PID[:SERIAL]] |
// --serial DEV` options (with --baud, --node and --timeout) and the session they open, a link
// plus a connected headlink Client. Shared by `vergence head ...` and `vergence run`.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>

#include "headlink/messages.hpp"
#include "vergence/link/client.hpp"
#include "vergence/transport/connection.hpp"

namespace vergence::app {

struct LinkOptions {
  std::string can;
  std::string usb;
  bool usb_given = false;
  std::string serial;
  int baud = 1'000'000;
  int node = headlink::kDefaultHeadNodeId;
  double timeout_s = 1.0;
};

// Adds --can, --usb, --serial (mutually exclusive), --baud, --node and --timeout to `c`.
void add_link_options(CLI::App* c, LinkOptions& o);

// True if one of --can, --usb or --serial was given.
bool link_given(const LinkOptions& o);

// The link the options name; throws CommandError if none was given.
transport::LinkSpec spec_of(const LinkOptions& o, bool promiscuous = false);

// An open link and a connected client (destroyed in that order: the client first).
struct Session {
  transport::Connection connection;
  std::unique_ptr<link::Client> client;
};

// Opens the link and handshakes. Throws CommandError naming what failed: exit code 1 for a
// link that cannot be opened, 3 when another program owns the link (the message names it) or
// the node did not answer, 2 for any other handshake failure
// (a version or schema mismatch).
// `make_tap`, if given, is asked for the channel's frame tap before the handshake (so that it
// sees every frame from the first Hello on); the tap lives and dies with the session's channel.
using TapFactory = std::function<transport::FrameTap(transport::MessageChannel&)>;
std::unique_ptr<Session> open_session(const LinkOptions& o, bool heartbeat = true,
                                      const TapFactory& make_tap = {});

}  // namespace vergence::app
