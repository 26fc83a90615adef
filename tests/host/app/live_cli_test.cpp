// `vergence run --live`: a simulated run served to a Foxglove WebSocket client we did not write
// (tests/js/live_client.mjs: @foxglove/ws-protocol's FoxgloveClient, every channel decoded with
// @foxglove/rosmsg2-serialization from the schema the server advertised). Loopback only.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cli_support.hpp"
#include "free_port.hpp"
#include "live_support.hpp"

namespace vergence::app {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using vergence::test::free_port;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vergence-live-cli-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(LiveCli, ARunServesEveryTopicOfItsStreamToAFoxgloveClient) {
  const fs::path dir = scratch("run");
  const int port_number = free_port();
  const std::string port = std::to_string(port_number);
  // The run paced to the wall clock for 6 s; the client joins as it starts and listens 4 s.
  const testing::LiveRun live = testing::run_with_live_clients(
      "run --scenario corridor-round-trip --realtime --duration 6 --no-record --out " +
          (dir / "out").string() + " --live 127.0.0.1:" + port,
      {port_number}, 4, dir);
  const testing::CliResult& run = live.command;
  ASSERT_EQ(live.client_status[0], 0) << live.client_log[0];
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("run: live view on ws://127.0.0.1:" + port), std::string::npos) << run.err;
  const nlohmann::json& r = live.seen[0];
  EXPECT_TRUE(r["error"].is_null()) << r["error"];
  EXPECT_TRUE(r["statuses"].empty()) << r["statuses"];
  // Every topic the run publishes, with its ROS 2 type; each decodes from the advertised schema.
  for (const char* topic :
       {"/run/info", "/slam/step", "/slam/pose", "/slam/features", "/slam/landmarks",
        "/slam/search", "/tf", "/odom", "/joint_states", "/camera/left/image_raw",
        "/camera/right/image_raw", "/camera/left/camera_info", "/camera/right/camera_info",
        "/head/status"}) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(r["channels"].contains(topic)) << r["channels"].dump(1);
    const auto& c = r["channels"][topic];
    EXPECT_GE(c["count"].get<int>(), 1);
    EXPECT_EQ(c["decoded"], c["count"]);
    EXPECT_TRUE(c["errors"].empty()) << c["errors"];
  }
  // At their rates: the cameras and the filter step at about 5 Hz of the run's time over the
  // span of stamps the client saw (a loaded machine paces the run slower than the wall clock,
  // and then the messages come slower too; none may be missing).
  for (const char* topic : {"/camera/left/image_raw", "/slam/step", "/tf"}) {
    const auto& c = r["channels"][topic];
    const double span_s =
        (c["lastTimestampNs"].get<double>() - c["firstTimestampNs"].get<double>()) * 1e-9;
    EXPECT_GE(c["count"].get<int>(), 4) << topic;
    EXPECT_GE(c["count"].get<double>(), 0.7 * 5.0 * span_s) << topic << " over " << span_s << " s";
  }
  const auto& image = r["channels"]["/camera/left/image_raw"]["first"];
  EXPECT_EQ(image["data"].size(),
            image["height"].get<std::size_t>() * image["step"].get<std::size_t>());
  EXPECT_EQ(r["channels"]["/run/info"]["first"]["scenario"], "corridor-round-trip");
}

// A replay paced to the recording serves it with the protocol's time: the recording's, going
// forward, as Foxglove's timeline shows it.
TEST(LiveCli, AReplayServesTheRecordingWithItsTime) {
  const fs::path dir = scratch("replay");
  const testing::CliResult recorded = run_cli(
      VERGENCE_EXE,
      "run --scenario corridor-round-trip --duration 6 --quiet --out " + (dir / "run").string(),
      dir);
  ASSERT_EQ(recorded.exit_code, 0) << recorded.err;
  const int port = free_port();
  const testing::LiveRun live = testing::run_with_live_clients(
      "replay " + (dir / "run" / "run.mcap").string() + " --realtime --quiet --no-record --out " +
          (dir / "replay").string() + " --live 127.0.0.1:" + std::to_string(port),
      {port}, 4, dir);
  ASSERT_EQ(live.client_status[0], 0) << live.client_log[0];
  ASSERT_EQ(live.command.exit_code, 0) << live.command.err;
  const nlohmann::json& r = live.seen[0];
  EXPECT_NE(r["serverInfo"]["capabilities"].dump().find("\"time\""), std::string::npos)
      << r["serverInfo"];
  EXPECT_GE(r["times"].get<int>(), 20) << "the time, as the replay goes (4 s at 20 ms steps)";
  EXPECT_FALSE(r["timeWentBack"].get<bool>());
  // The recording's times: seconds of the simulated run, not the wall clock's.
  EXPECT_LT(r["lastTimeNs"].get<double>(), 7e9);
  EXPECT_GT(r["lastTimeNs"].get<double>(), r["firstTimeNs"].get<double>());
  EXPECT_GE(r["channels"]["/slam/step"]["count"].get<int>(), 5);
  EXPECT_EQ(r["channels"]["/slam/step"]["decoded"], r["channels"]["/slam/step"]["count"]);
}

TEST(LiveCli, ABadAddressOrAPortInUseIsRefusedBeforeTheRunStarts) {
  const fs::path dir = scratch("bad");
  const testing::CliResult bad = run_cli(VERGENCE_EXE,
                                         "run --scenario corridor-round-trip --no-record --out " +
                                             (dir / "out").string() + " --live localhost:x",
                                         dir);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--live localhost:x: 'localhost:x': expected [ADDR:]PORT"),
            std::string::npos)
      << bad.err;
  // A port in use: held by a listening socket of this test.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const testing::CliResult busy = run_cli(VERGENCE_EXE,
                                          "run --scenario corridor-round-trip --no-record --out " +
                                              (dir / "out2").string() + " --live " + port,
                                          dir);
  ::close(fd);
  EXPECT_EQ(busy.exit_code, 2) << busy.err;
  EXPECT_NE(busy.err.find("cannot listen on 127.0.0.1:" + port), std::string::npos) << busy.err;
  EXPECT_FALSE(fs::exists(dir / "out2" / "metrics.json")) << "no run";
}

}  // namespace
}  // namespace vergence::app
