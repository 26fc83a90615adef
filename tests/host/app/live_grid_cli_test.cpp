// The live view of a cooperative-grid run and of its replay: each vehicle process serves its own
// stream (the first on --live's port, the next on the one after), and a replay of a vehicle's
// recording serves it with the recording's time — to Foxglove clients we did not write
// (live_support.hpp). Loopback only.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "free_port.hpp"
#include "live_support.hpp"

namespace vergence::app {
namespace {

namespace fs = std::filesystem;
using testing::run_with_live_clients;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vergence-live-grid-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void expect_delivered(const nlohmann::json& seen, const std::string& topic, int at_least) {
  SCOPED_TRACE(topic);
  ASSERT_TRUE(seen["channels"].contains(topic)) << seen["channels"].dump(1).substr(0, 3000);
  const auto& c = seen["channels"][topic];
  EXPECT_GE(c["count"].get<int>(), at_least);
  EXPECT_EQ(c["decoded"], c["count"]);
  EXPECT_TRUE(c["errors"].empty()) << c["errors"];
}

TEST(LiveGridCli, EachVehicleOfACooperativeRunServesItsMapsAndMovingObjects) {
  const fs::path dir = scratch("run");
  const int port = vergence::test::free_port_pair();
  const auto r = run_with_live_clients(
      "run --scenario two-vehicles-campus --set duration_s=20 --quiet --no-record --out " +
          (dir / "out").string() + " --live 127.0.0.1:" + std::to_string(port),
      {port, port + 1}, 90, dir, /*until_close=*/true);
  ASSERT_EQ(r.command.exit_code, 0) << r.command.err;
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(r.client_status[i], 0) << r.client_log[i];
    const std::string name = i == 0 ? "a" : "b";
    SCOPED_TRACE("vehicle " + name);
    EXPECT_NE(r.command.err.find("run[" + name + "]: live view on ws://127.0.0.1:" +
                                 std::to_string(port + static_cast<int>(i))),
              std::string::npos)
        << r.command.err;
    const nlohmann::json& seen = r.seen[i];
    EXPECT_TRUE(seen["error"].is_null()) << seen["error"];
    // Its maps as they grow (the merged one after the first merge), its moving objects, its
    // scans and poses: only its own. The client listened from the vehicle's start (or nearly:
    // the run does not wait for it) until its server closed at the vehicle's end.
    EXPECT_TRUE(seen["closed"].get<bool>());
    expect_delivered(seen, "/" + name + "/local_map", 3);
    expect_delivered(seen, "/" + name + "/merged_map", 1);
    expect_delivered(seen, "/" + name + "/moving_objects", 2);
    expect_delivered(seen, "/" + name + "/scan", 5);
    expect_delivered(seen, "/" + name + "/local_pose", 5);
    expect_delivered(seen, "/tf", 2);
    const std::string other = i == 0 ? "/b/" : "/a/";
    for (const auto& [topic, c] : seen["channels"].items())
      EXPECT_NE(topic.rfind(other, 0), 0U) << topic << " is the other vehicle's";
    const auto& map = seen["channels"]["/" + name + "/merged_map"]["first"];
    EXPECT_EQ(map["data"].size(),
              map["info"]["width"].get<std::size_t>() * map["info"]["height"].get<std::size_t>());
  }
}

TEST(LiveGridCli, AVehiclesReplayServesItWithTheRecordingsTime) {
  const fs::path dir = scratch("replay");
  const testing::CliResult recorded =
      testing::run_cli(VERGENCE_EXE,
                       "run --scenario two-vehicles-campus --set duration_s=10 --quiet --out " +
                           (dir / "run").string(),
                       dir);
  ASSERT_EQ(recorded.exit_code, 0) << recorded.err;
  const int port = vergence::test::free_port();
  const auto r = run_with_live_clients("replay " + (dir / "run" / "vehicle-a.mcap").string() +
                                           " --realtime --to 6 --quiet --no-record --out " +
                                           (dir / "replay").string() +
                                           " --live 127.0.0.1:" + std::to_string(port),
                                       {port}, 3, dir);
  ASSERT_EQ(r.client_status[0], 0) << r.client_log[0];
  ASSERT_EQ(r.command.exit_code, 0) << r.command.err;
  const nlohmann::json& seen = r.seen[0];
  EXPECT_NE(seen["serverInfo"]["capabilities"].dump().find("\"time\""), std::string::npos)
      << seen["serverInfo"];
  EXPECT_GE(seen["times"].get<int>(), 20) << "the time, as the replay goes (3 s at 20 ms steps)";
  EXPECT_FALSE(seen["timeWentBack"].get<bool>());
  EXPECT_LT(seen["lastTimeNs"].get<double>(), 7e9) << "the recording's seconds";
  expect_delivered(seen, "/a/local_map", 1);
  expect_delivered(seen, "/a/scan", 10);
  expect_delivered(seen, "/a/moving_objects", 2);
}

}  // namespace
}  // namespace vergence::app
