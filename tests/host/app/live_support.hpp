// A `vergence` command that serves a live view, run beside Foxglove WebSocket clients we did not
// write (tests/js/live_client.mjs: @foxglove/ws-protocol's FoxgloveClient, every message decoded
// with @foxglove/rosmsg2-serialization from the schema the server advertised), one per port,
// each listening for `seconds` from its connection (with `until_close`: until the server closes
// the connection, `seconds` at most). Loopback only.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"

namespace vergence::app::testing {

struct LiveRun {
  CliResult command;                 // the vergence command
  std::vector<int> client_status;    // each client's exit status (0: it connected and wrote)
  std::vector<nlohmann::json> seen;  // what each client saw (live_client.mjs's JSON)
  std::vector<std::string> client_log;
};

inline LiveRun run_with_live_clients(const std::string& args, const std::vector<int>& ports,
                                     int seconds, const std::filesystem::path& dir,
                                     bool until_close = false) {
  LiveRun r;
  std::thread runner([&] { r.command = run_cli(VERGENCE_EXE, args, dir); });
  const std::filesystem::path js =
      std::filesystem::path{VERGENCE_SOURCE_DIR} / "tests" / "js" / "live_client.mjs";
  std::vector<std::thread> clients;
  r.client_status.assign(ports.size(), -1);
  for (std::size_t i = 0; i < ports.size(); ++i) {
    clients.emplace_back([&, i] {
      const std::string n = std::to_string(i);
      const std::string cmd =
          "node '" + js.string() + "' ws://127.0.0.1:" + std::to_string(ports[i]) + " " +
          std::to_string(seconds) + " '" + (dir / ("client" + n + ".json")).string() + "'" +
          (until_close ? " --until-close" : "") + " > '" +
          (dir / ("client" + n + ".log")).string() + "' 2>&1";
      r.client_status[i] = std::system(cmd.c_str());
    });
  }
  for (auto& c : clients)
    c.join();
  runner.join();
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const std::string n = std::to_string(i);
    r.client_log.push_back(slurp(dir / ("client" + n + ".log")));
    std::ifstream in{dir / ("client" + n + ".json")};
    r.seen.push_back(in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json{});
  }
  return r;
}

}  // namespace vergence::app::testing
