// headlink-busload: worst-case bit-stuffed CAN bus load of a telemetry configuration, on
// classic CAN at 1 Mbit/s and CAN FD at 1/5 Mbit/s. Prints a table, or with --json one
// object with classic_1mbit_load and fd_1m_5m_load (fractions of the bus) and the streams.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headlink/busload.hpp"
#include "headlink/messages.hpp"
#include "run_tool.hpp"

namespace {

using headlink::MessageId;
namespace bl = headlink::busload;

std::string name_of(MessageId id) {
  const headlink::MessageInfo* info = headlink::find_message(static_cast<std::uint8_t>(id));
  return info != nullptr ? std::string(info->name) : std::string("?");
}

}  // namespace

static int tool_main(int argc, char** argv) {
  CLI::App app{"Worst-case CAN bus load of a headlink telemetry configuration"};
  double axis_states_hz = headlink::kDefaultTelemetryRateHz;
  double odometry_hz = headlink::kDefaultTelemetryRateHz;
  double heartbeat_hz = 1e6 / headlink::kHeartbeatPeriodUs;
  double status_hz = 1e6 / headlink::kNodeStatusPeriodUs;
  double axis_state_hz = 0;
  double capture_hz = 0;
  bool json = false;
  bool check = false;
  app.add_option("--axis-states-hz", axis_states_hz, "AxisStates (all axes, compact) rate")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--odometry-hz", odometry_hz, "Odometry rate")->check(CLI::NonNegativeNumber);
  app.add_option("--heartbeat-hz", heartbeat_hz, "host Heartbeat rate")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--status-hz", status_hz, "NodeStatus rate")->check(CLI::NonNegativeNumber);
  app.add_option("--axis-state-hz", axis_state_hz, "AxisState (detailed, one axis) rate")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--capture-hz", capture_hz, "camera trigger rate (CaptureEvent)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", json, "print one JSON object instead of the table");
  app.add_flag("--check", check,
               "exit with status 1 if the classic load exceeds the 40 % design limit");
  CLI11_PARSE(app, argc, argv);

  std::vector<bl::Stream> streams{{MessageId::axis_states, axis_states_hz},
                                  {MessageId::odometry, odometry_hz},
                                  {MessageId::heartbeat, heartbeat_hz},
                                  {MessageId::node_status, status_hz}};
  if (axis_state_hz > 0) streams.push_back({MessageId::axis_state, axis_state_hz});
  if (capture_hz > 0) streams.push_back({MessageId::capture_event, capture_hz});
  const bl::Total total = bl::total_load(streams);

  if (json) {
    nlohmann::json out;
    out["classic_1mbit_load"] = total.classic;
    out["fd_1m_5m_load"] = total.fd;
    out["classic_limit"] = bl::kClassicLoadLimit;
    out["streams"] = nlohmann::json::array();
    for (const auto& s : streams) {
      const bl::StreamLoad l = bl::stream_load(s);
      out["streams"].push_back({{"message", name_of(s.id)},
                                {"rate_hz", l.rate_hz},
                                {"payload_bytes", l.payload_bytes},
                                {"classic_frames", l.classic_frames},
                                {"classic_load", l.classic_s_per_s},
                                {"fd_frames", l.fd_frames},
                                {"fd_load", l.fd_s_per_s}});
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%-12s %8s %8s %8s %10s %6s %10s\n", "message", "rate Hz", "payload", "classic",
                "classic %", "FD", "FD %");
    for (const auto& s : streams) {
      const bl::StreamLoad l = bl::stream_load(s);
      std::printf("%-12s %8.1f %8zu %8zu %10.2f %6zu %10.2f\n", name_of(s.id).c_str(), l.rate_hz,
                  l.payload_bytes, l.classic_frames, 100.0 * l.classic_s_per_s, l.fd_frames,
                  100.0 * l.fd_s_per_s);
    }
    std::printf("%-12s %8s %8s %8s %10.2f %6s %10.2f\n", "total", "", "", "", 100.0 * total.classic,
                "", 100.0 * total.fd);
    std::printf(
        "(frames per transfer; worst-case bit stuffing; classic CAN 1 Mbit/s, CAN FD "
        "1 Mbit/s nominal / 5 Mbit/s data; design limit %.0f %% classic)\n",
        100.0 * bl::kClassicLoadLimit);
  }
  if (check && total.classic > bl::kClassicLoadLimit) {
    std::fprintf(stderr, "headlink-busload: classic load %.1f %% exceeds the %.0f %% limit\n",
                 100.0 * total.classic, 100.0 * bl::kClassicLoadLimit);
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return headlink::tools::run_tool("headlink-busload", tool_main, argc, argv);
}
