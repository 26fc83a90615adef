// `vergence run` records by default (OUT/run.mcap; --record FILE, --no-record), and `vergence
// record info` says what a recording holds — also of one cut short, and clearly of a file that
// is not one.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_support.hpp"

#ifdef VERGENCE_EXE

namespace {

namespace fs = std::filesystem;
namespace testing_cli = vergence::app::testing;

class RecordCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vergence-record-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  testing_cli::CliResult vergence(const std::string& args) {
    return testing_cli::run_cli(VERGENCE_EXE, args, dir_);
  }
  fs::path dir_;
};

TEST_F(RecordCli, ARunIsRecordedAndInfoListsItsChannels) {
  const auto run = vergence("run --quiet --scenario corridor-round-trip --duration 3 --out " +
                            (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_TRUE(fs::exists(dir_ / "out" / "run.mcap")) << "recorded by default";
  EXPECT_NE(run.err.find("run: recorded "), std::string::npos) << run.err;

  const auto info = vergence("record info --json " + (dir_ / "out" / "run.mcap").string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_TRUE(j["indexed"].get<bool>());
  EXPECT_FALSE(j["truncated"].get<bool>());
  EXPECT_EQ(j["profile"], "ros2");
  EXPECT_GT(j["duration_s"].get<double>(), 2.0);
  EXPECT_TRUE(j["compression"].contains("zstd"));
  std::map<std::string, nlohmann::json> by_topic;
  for (const auto& c : j["channels"])
    by_topic[c["topic"].get<std::string>()] = c;
  ASSERT_TRUE(by_topic.contains("/camera/left/image_raw"));
  EXPECT_EQ(by_topic["/camera/left/image_raw"]["type"], "sensor_msgs/msg/Image");
  EXPECT_GT(by_topic["/camera/left/image_raw"]["messages"].get<int>(), 5);
  ASSERT_TRUE(by_topic.contains("/robot/port"));
  EXPECT_EQ(by_topic["/slam/step"]["encoding"], "cdr");
  EXPECT_GT(by_topic["/slam/step"]["rate_hz"].get<double>(), 1.0);

  const auto text = vergence("record info " + (dir_ / "out" / "run.mcap").string());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("/slam/step"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("vergence_msgs/msg/ActiveStep [cdr]"), std::string::npos) << text.out;

  // Cut short, as by a power cut half-way: what was recovered is said, and how much was lost.
  const fs::path cut = dir_ / "cut.mcap";
  fs::copy_file(dir_ / "out" / "run.mcap", cut);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  const auto half = vergence("record info --json " + cut.string());
  ASSERT_EQ(half.exit_code, 0) << half.err;
  const auto h = nlohmann::json::parse(half.out);
  EXPECT_TRUE(h["truncated"].get<bool>());
  EXPECT_FALSE(h["indexed"].get<bool>());
  EXPECT_NE(h["recovery"].get<std::string>().find("lost"), std::string::npos) << h["recovery"];
  EXPECT_GT(h["messages"].get<int>(), 0);
  EXPECT_LT(h["messages"].get<int>(), j["messages"].get<int>());
}

TEST_F(RecordCli, NoRecordWritesNoneAndRecordNamesTheFile) {
  const auto none =
      vergence("run --quiet --scenario corridor-round-trip --duration 1 --no-record --out " +
               (dir_ / "a").string());
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_FALSE(fs::exists(dir_ / "a" / "run.mcap"));
  const auto named =
      vergence("run --quiet --scenario corridor-round-trip --duration 1 --out " +
               (dir_ / "b").string() + " --record " + (dir_ / "elsewhere" / "x.mcap").string());
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_TRUE(fs::exists(dir_ / "elsewhere" / "x.mcap"));
  EXPECT_FALSE(fs::exists(dir_ / "b" / "run.mcap"));
}

TEST_F(RecordCli, ARecordingThatCannotBeWrittenStopsTheRunBeforeItStarts) {
  const auto r = vergence("run --quiet --scenario corridor-round-trip --duration 1 --out " +
                          (dir_ / "c").string() + " --record /proc/version/x.mcap");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--record"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "c" / "metrics.json")) << "nothing was run";
}

TEST_F(RecordCli, InfoOnAFileThatIsNoRecordingNamesIt) {
  std::ofstream{dir_ / "not.mcap"} << "this is not an MCAP file at all\n";
  const auto r = vergence("record info " + (dir_ / "not.mcap").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not.mcap"), std::string::npos) << r.err;
  const auto missing = vergence("record info " + (dir_ / "missing.mcap").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("missing.mcap"), std::string::npos) << missing.err;
}

TEST_F(RecordCli, AReplayOfAShortRunIsItAndAChangedOneSaysWhereItLeftTheRecording) {
  const auto run = vergence("run --quiet --scenario corridor-round-trip --duration 2 --out " +
                            (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "out" / "run.mcap").string();
  const auto same = vergence("replay --quiet " + file + " --out " + (dir_ / "same").string());
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_NE(same.out.find("every robot call answered as recorded"), std::string::npos) << same.out;
  EXPECT_EQ(testing_cli::slurp(dir_ / "out" / "trajectory_est.tum"),
            testing_cli::slurp(dir_ / "same" / "trajectory_est.tum"));
  EXPECT_TRUE(fs::exists(dir_ / "same" / "run.mcap")) << "a replay is recorded too";
  // The scenario given again, at its own length: the replay runs past the recording's 2 s.
  const auto longer =
      vergence("replay --quiet --no-record " + file + " --scenario corridor-round-trip --out " +
               (dir_ / "longer").string());
  ASSERT_EQ(longer.exit_code, 0) << longer.err;
  EXPECT_NE(longer.err.find("the replay left the recording at robot call"), std::string::npos)
      << longer.err;
  EXPECT_NE(longer.out.find("left the recording: answered by time from there"), std::string::npos)
      << longer.out;
  EXPECT_TRUE(fs::exists(dir_ / "longer" / "metrics.json"));
}

TEST_F(RecordCli, AReplayOfAFileThatHoldsNoRunIsRefusedByName) {
  std::ofstream{dir_ / "junk.mcap"} << "junk";
  const auto junk =
      vergence("replay " + (dir_ / "junk.mcap").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(junk.exit_code, 2) << junk.err;
  EXPECT_NE(junk.err.find("junk.mcap"), std::string::npos) << junk.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "metrics.json"));
}

}  // namespace

#endif  // VERGENCE_EXE
