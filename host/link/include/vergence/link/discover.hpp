// Finding head controllers on a CAN bus: the nodes that answer a broadcast Hello, for
// `vergence head list` (USB devices are listed by transport::list_usb_devices).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "headlink/messages.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::link {

// Sends a Hello to every node on `interface` (SocketCAN) and returns the Hellos that come back
// within `listen`, in their order. Throws transport::LinkError when the interface cannot be
// opened.
std::vector<headlink::Hello> probe_can_nodes(const std::string& interface,
                                             transport::Duration listen = std::chrono::milliseconds{
                                                 300});

}  // namespace vergence::link
