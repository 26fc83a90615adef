#include "vergence/app/live_option.hpp"

#include <cstdio>

#include "vergence/app/command.hpp"

namespace vergence::app {

std::shared_ptr<live::Server> start_live_server(const std::string& listen, const char* command,
                                                bool replay) {
  std::shared_ptr<live::Server> server;
  try {
    live::ServerOptions o = live::listen_options(listen);
    o.announce_time = replay;
    o.www_root = live::default_www_root();
    server = std::make_shared<live::Server>(o);
  } catch (const live::ServerError& e) {
    throw usage_error("--live " + listen + ": " + e.what());
  }
  const char* address = server->options().address.c_str();
  const auto port = static_cast<unsigned>(server->port());
  std::fprintf(stderr,
               "%s: live view on ws://%s:%u (Foxglove or Lichtblick: open a Foxglove WebSocket "
               "connection to it; docs/live.md); dashboard: http://%s:%u/\n",
               command, address, port, address, port);
  return server;
}

}  // namespace vergence::app
