// `vergence replay` of grid vehicles' recordings, refused before anything runs where the files
// cannot be what the user meant: each error names the file and what is wrong, exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "cli_support.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::app {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::run_cli;

struct ReplayVehiclesCli : ::testing::Test {
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("replay-vehicles-cli-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }

  // A vehicle's recording with its metadata and `scans` scan inputs.
  fs::path vehicle_file(const std::string& file, const std::string& vehicle, int scans) const {
    const fs::path path = dir / file;
    record::Recorder r{path};
    r.add_metadata("vergence.run", {{"kind", "cooperative-grid"},
                                    {"scenario", "two-vehicles-campus"},
                                    {"seed", "1"},
                                    {"vehicle", vehicle},
                                    {"robot", "x_" + vehicle},
                                    {"other_robot", "x_other"}});
    for (int i = 0; i < scans; ++i) {
      topics::VehicleInput in;
      in.kind = topics::VehicleInput::kScan;
      in.t_s = 0.1 * (i + 1);
      in.values = {-1.0, 0.01, 30.0};
      in.ranges = {5.0F};
      topics::Message m;
      m.topic = "/" + vehicle + "/input";
      m.stamp = topics::Time::from_seconds(in.t_s);
      m.payload = std::make_shared<const topics::Payload>(in);
      r.receive(m);
    }
    r.close();
    return path;
  }

  CliResult replay(const std::string& args) const {
    return run_cli(VERGENCE_EXE, "replay --quiet " + args, dir);
  }

  fs::path dir;
};

TEST_F(ReplayVehiclesCli, AVehicleRecordingWithoutInputsIsRefusedByName) {
  const fs::path f = vehicle_file("vehicle-a.mcap", "a", 0);
  const CliResult r = replay(f.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(f.string() + ": no inputs of vehicle a (/a/input) to replay"),
            std::string::npos)
      << r.err;
}

TEST_F(ReplayVehiclesCli, TheSameVehicleTwiceIsRefused) {
  const fs::path a = vehicle_file("a1.mcap", "a", 2);
  const fs::path b = vehicle_file("a2.mcap", "a", 2);
  const CliResult r = replay(a.string() + " " + b.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(b.string() + ": a second recording of vehicle a"), std::string::npos)
      << r.err;
}

TEST_F(ReplayVehiclesCli, AVehicleTheScenarioDoesNotHaveIsRefused) {
  const fs::path z = vehicle_file("vehicle-z.mcap", "z", 2);
  const CliResult r = replay(z.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("vehicle z is not one of scenario two-vehicles-campus"), std::string::npos)
      << r.err;
}

TEST_F(ReplayVehiclesCli, OneRecordFileForTwoVehiclesIsRefused) {
  const fs::path a = vehicle_file("vehicle-a.mcap", "a", 2);
  const fs::path b = vehicle_file("vehicle-b.mcap", "b", 2);
  const CliResult r = replay(a.string() + " " + b.string() + " --out " + (dir / "out").string() +
                             " --record " + (dir / "one.mcap").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--record names one file"), std::string::npos) << r.err;
}

TEST_F(ReplayVehiclesCli, AReplayIntoTheFolderOfItsRecordingDoesNotOverwriteIt) {
  const fs::path a = vehicle_file("vehicle-a.mcap", "a", 2);
  const auto size = fs::file_size(a);
  const CliResult r = replay(a.string() + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("would write its recording over the one it reads"), std::string::npos)
      << r.err;
  EXPECT_EQ(fs::file_size(a), size);
}

TEST_F(ReplayVehiclesCli, TwoRecordingsOfTheVisionRobotAreRefused) {
  const fs::path f = dir / "run.mcap";
  {
    record::Recorder rec{f};
    rec.add_metadata("vergence.run", {{"scenario", "corridor-round-trip"}});
    rec.close();
  }
  const CliResult r = replay(f.string() + " " + f.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("give one recording of the active-vision robot (2 given)"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace vergence::app

namespace vergence::app {
namespace {

// The window and the settings are the vision replay's options, checked against the vehicle's
// recording and its scenario before anything runs.
TEST_F(ReplayVehiclesCli, AWindowOrSettingTheRecordingCannotTakeIsRefusedByName) {
  const fs::path a = vehicle_file("vehicle-a.mcap", "a", 2);  // scans at 0.1 and 0.2 s
  const struct {
    const char* option;
    const char* expected;
  } cases[] = {
      {"--to 5", "vehicle-a.mcap: --to 5 is after the recording's end (0.2 s)"},
      {"--from 0.3", "vehicle-a.mcap: --from 0.3 is after the recording's end (0.2 s)"},
      {"--from 0.2 --to 0.1", "--from 0.2 is after --to 0.1"},
      {"--set slam.prob_hit=0.3",
       "--set slam.prob_hit=0.3: expected a number in [0.51, 0.99], got '0.3'"},
      {"--set min_visible_features=3", "--set min_visible_features=3: unknown key"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.option);
    const CliResult r = replay(a.string() + " --out " + (dir / "out").string() + " " + c.option);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "vehicle-a.json"));
}

}  // namespace
}  // namespace vergence::app
