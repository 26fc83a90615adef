// `--live [ADDR:]PORT` of `run` and `replay`: the live view's server (docs/live.md), listening
// before the run starts, so that a bad address or a port in use ends the command at once (a
// usage error, exit 2) and a user sees where to connect.
#pragma once

#include <memory>
#include <string>

#include "vergence/live/server.hpp"

namespace vergence::app {

// `command` prefixes the line that says where to connect ("run", "replay"). `replay`: the
// server announces the protocol's time (the recording's).
std::shared_ptr<live::Server> start_live_server(const std::string& listen, const char* command,
                                                bool replay);

}  // namespace vergence::app
