// `vergence run` records by default (OUT/run.mcap; --record FILE, --no-record), and `vergence
// record info` says what a recording holds — also of one cut short, and clearly of a file that
// is not one.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "vergence/grid/map_io.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/topic_writer.hpp"
#include "vergence/record/writer.hpp"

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

// A TUM file's pose lines (its comment line left out), and the time of each.
std::vector<std::string> tum_lines(const fs::path& file) {
  std::vector<std::string> lines;
  std::istringstream in{testing_cli::slurp(file)};
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  return lines;
}

double tum_time(const std::string& line) {
  return std::stod(line.substr(0, line.find(' ')));
}

nlohmann::json metrics_of(const fs::path& dir) {
  std::ifstream in{dir / "metrics.json"};
  return nlohmann::json::parse(in);
}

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

  // The lockstep link to the emulated head controller, both ways, on the simulated clock (a
  // 3 s run takes a fraction of that on the wall), and `head decode` reads it.
  ASSERT_TRUE(by_topic.contains("/headlink/frames"));
  EXPECT_GT(by_topic["/headlink/frames"]["messages"].get<int>(), 300) << "~480 frames a second";
  const auto decoded = vergence("head decode " + (dir_ / "out" / "run.mcap").string());
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  EXPECT_NE(decoded.out.find(" tx 1->10 "), std::string::npos);
  EXPECT_NE(decoded.out.find(" rx 10->1 AxisStates "), std::string::npos);
  EXPECT_NE(decoded.err.find(" 0 framing errors"), std::string::npos) << decoded.err;
  const std::string last = decoded.out.substr(decoded.out.rfind("\n(", decoded.out.size() - 2));
  EXPECT_GT(std::stod(last.substr(2)), 2.5) << "stamped on the simulated clock: " << last;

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

TEST_F(RecordCli, ExportWritesPosesImagesJointsAndGridsInTheirToolsFormats) {
  const auto run = vergence("run --quiet --scenario corridor-round-trip --duration 2 --out " +
                            (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "out" / "run.mcap").string();
  const auto info = nlohmann::json::parse(vergence("record info --json " + file).out);
  std::map<std::string, int> count;
  for (const auto& c : info["channels"])
    count[c["topic"].get<std::string>()] = c["messages"].get<int>();

  ASSERT_EQ(vergence("record export " + file + " --topic /slam/pose --out " +
                     (dir_ / "pose.tum").string())
                .exit_code,
            0);
  std::ifstream tum{dir_ / "pose.tum"};
  int lines = 0;
  for (std::string line; std::getline(tum, line);) {
    if (line.empty() || line[0] == '#') continue;
    ++lines;
    std::istringstream in{line};
    double v[8] = {};
    for (double& x : v)
      in >> x;
    EXPECT_FALSE(in.fail()) << "eight numbers: " << line;
    EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1.0, 1e-6) << line;
  }
  EXPECT_EQ(lines, count["/slam/pose"]);

  ASSERT_EQ(vergence("record export " + file + " --topic /camera/left/image_raw --out " +
                     (dir_ / "left").string())
                .exit_code,
            0);
  const cv::Mat first = cv::imread((dir_ / "left" / "000000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(first.cols, 640);
  EXPECT_EQ(first.rows, 480);
  int pngs = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "left"))
    ++pngs;
  EXPECT_EQ(pngs, count["/camera/left/image_raw"]);

  ASSERT_EQ(vergence("record export " + file + " --topic /joint_states --out " +
                     (dir_ / "joints.csv").string())
                .exit_code,
            0);
  std::ifstream csv{dir_ / "joints.csv"};
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "timestamp,head_pan,head_elevation,head_vergence_left,head_vergence_right");

  const auto refused =
      vergence("record export " + file + " --topic /slam/step --out " + (dir_ / "x").string());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("vergence_msgs/msg/ActiveStep"), std::string::npos) << refused.err;

  // A grid (as the grid vehicles publish them): the last one, as map_server reads it.
  {
    vergence::record::Writer w{dir_ / "grid.mcap"};
    vergence::record::TopicWriter t{w};
    vergence::topics::OccupancyGrid g;
    g.header.frame_id = "map";
    g.info.resolution = 0.25F;
    g.info.width = 3;
    g.info.height = 2;
    g.info.origin.position = {1.0, -2.0, 0.0};
    g.data = {0, 100, -1, 50, 0, 100};
    t.write("/a/local_map", g, 1);
    g.data[0] = 100;
    t.write("/a/local_map", g, 2);
    w.close();
  }
  ASSERT_EQ(vergence("record export " + (dir_ / "grid.mcap").string() +
                     " --topic /a/local_map --out " + (dir_ / "map.yaml").string())
                .exit_code,
            0);
  const vergence::grid::OccupancyGrid m = vergence::grid::load_map(dir_ / "map.yaml");
  EXPECT_EQ(m.width(), 3);
  EXPECT_DOUBLE_EQ(m.resolution_m(), 0.25);
  EXPECT_DOUBLE_EQ(m.origin().x, 1.0);
  EXPECT_GT(m.probability(0, 0), 0.9) << "the last grid";
  EXPECT_FALSE(m.is_known(2, 0));
}

// --to and --from on a short run: the replay up to S is the full replay's first part and ends
// there; a replay from S is a seek whose outputs and recording hold the full replay from S on.
TEST_F(RecordCli, ReplayToAndFromCutTheFullReplayAtTheirTime) {
  const auto run = vergence("run --quiet --scenario corridor-round-trip --duration 8 --out " +
                            (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "out" / "run.mcap").string();
  const auto full =
      vergence("replay --quiet --no-record " + file + " --out " + (dir_ / "full").string());
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const std::vector<std::string> all = tum_lines(dir_ / "full" / "trajectory_est.tum");
  ASSERT_GT(all.size(), 40U);

  const double s = 4.0, period = 0.1;  // the scenario's 10 Hz
  const auto to = vergence("replay --quiet " + file + " --to 4 --out " + (dir_ / "to").string());
  ASSERT_EQ(to.exit_code, 0) << to.err;
  EXPECT_NE(to.out.find("every robot call up to --to answered as recorded"), std::string::npos)
      << to.out;
  EXPECT_NE(to.err.find("the run ends at --to 4 s"), std::string::npos) << to.err;
  const std::vector<std::string> first = tum_lines(dir_ / "to" / "trajectory_est.tum");
  ASSERT_GT(first.size(), 15U);
  ASSERT_LT(first.size(), all.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(first[i], all[i]) << "pose " << i << " is the full replay's";
    ASSERT_LT(tum_time(first[i]), s + period + 1e-6) << "the last step is the first at or after S";
  }
  EXPECT_GE(tum_time(first.back()), s - 1e-6) << "and it goes up to S";
  const nlohmann::json to_metrics = metrics_of(dir_ / "to");
  EXPECT_EQ(to_metrics["replay"]["to_s"].get<double>(), s);
  EXPECT_TRUE(to_metrics["replay"]["from_s"].is_null());
  EXPECT_TRUE(to_metrics["replay"]["exact"].get<bool>());
  EXPECT_LT(to_metrics["sim_time_s"].get<double>(), s + 1.0);
  EXPECT_TRUE(fs::exists(dir_ / "to" / "run.mcap"));

  const auto from =
      vergence("replay --quiet " + file + " --from 4 --out " + (dir_ / "from").string());
  ASSERT_EQ(from.exit_code, 0) << from.err;
  const std::vector<std::string> last = tum_lines(dir_ / "from" / "trajectory_est.tum");
  std::vector<std::string> all_from_s;
  for (const auto& line : all)
    if (tum_time(line) >= s - 1e-9) all_from_s.push_back(line);
  EXPECT_EQ(last, all_from_s) << "the full replay's estimate from S on, and nothing before";
  EXPECT_EQ(metrics_of(dir_ / "from")["replay"]["from_s"].get<double>(), s);
  // Its recording starts at S, but for the run's description.
  const vergence::record::Reader rec{dir_ / "from" / "run.mcap"};
  std::size_t poses = 0, infos = 0;
  for (const auto& m : rec.read_messages()) {
    if (m.topic == "/run/info") ++infos;
    if (m.topic != "/slam/pose") continue;
    ++poses;
    EXPECT_GE(m.log_time_ns, 4'000'000'000ULL - 1) << "a pose before --from was recorded";
  }
  EXPECT_EQ(poses, last.size());
  EXPECT_EQ(infos, 1U);
  for (const auto& meta : rec.metadata()) {
    if (meta.name != "vergence.run") continue;
    EXPECT_EQ(meta.metadata.at("from_s"), "4");
    EXPECT_EQ(meta.metadata.at("replay_of"), file);
  }

  // --realtime takes the same path (paced from --from on: a window of 0.3 s here); the pacing
  // itself is tested on a clock of the test's own (record.ReplayOptions).
  const auto paced = vergence("replay --quiet --no-record --realtime " + file +
                              " --from 7.5 --to 7.8 --out " + (dir_ / "paced").string());
  ASSERT_EQ(paced.exit_code, 0) << paced.err;
  EXPECT_TRUE(metrics_of(dir_ / "paced")["replay"]["realtime"].get<bool>());
}

TEST_F(RecordCli, ReplayWindowsOutsideTheRecordingAreUsageErrors) {
  const auto run = vergence("run --quiet --scenario corridor-round-trip --duration 2 --out " +
                            (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "out" / "run.mcap").string();
  // Each refused with exit 2 and the message (a part of it) given.
  const auto refused = [&](const std::string& options, const std::string& message) {
    const auto r = vergence("replay --quiet --no-record " + file + " " + options + " --out " +
                            (dir_ / "o").string());
    EXPECT_EQ(r.exit_code, 2) << options;
    EXPECT_NE(r.err.find(message), std::string::npos) << options << ": " << r.err;
  };
  refused("--from 1.5 --to 1", "--from 1.5 is after --to 1: the window would be empty");
  refused("--from=-1", "--from -1: expected seconds from the start of the recorded run");
  refused("--to 30", "run.mcap: --to 30 is after the recording's end (2.");
  refused("--to soon", "--to");
  EXPECT_FALSE(fs::exists(dir_ / "o" / "metrics.json")) << "nothing was started";
}

// --set on the recorded data: an option the replay cannot change anything with stays exact, one
// that changes what the pipeline asks leaves the recording and says where; a bad one is refused
// before anything starts. A run's own --set is in its recording, and its replay applies it.
TEST_F(RecordCli, ReplaySetChangesAnOptionOnTheRecordedData) {
  const auto run = vergence(
      "run --quiet --scenario corridor-round-trip --duration 3 --set frame_rate_hz=8 "
      "--out " +
      (dir_ / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = (dir_ / "out" / "run.mcap").string();
  const auto same = vergence("replay --quiet " + file + " --out " + (dir_ / "same").string());
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_NE(same.out.find("every robot call answered as recorded"), std::string::npos)
      << "the run's own --set applied again: " << same.out << same.err;
  EXPECT_EQ(testing_cli::slurp(dir_ / "out" / "trajectory_est.tum"),
            testing_cli::slurp(dir_ / "same" / "trajectory_est.tum"));
  {
    const vergence::record::Reader rec{dir_ / "same" / "run.mcap"};
    bool found = false;
    for (const auto& meta : rec.metadata())
      if (meta.name == "vergence.run") {
        found = true;
        EXPECT_EQ(meta.metadata.at("set"), "frame_rate_hz=8");
      }
    EXPECT_TRUE(found) << "the replay's recording says what it was run with";
  }
  // slip_scale is the simulated plant's: a replay has none, so nothing changes.
  const auto unchanged = vergence("replay --quiet --no-record " + file +
                                  " --set slip_scale=2 --out " + (dir_ / "unchanged").string());
  ASSERT_EQ(unchanged.exit_code, 0) << unchanged.err;
  EXPECT_NE(unchanged.out.find("every robot call answered as recorded"), std::string::npos)
      << unchanged.out;
  const nlohmann::json m = metrics_of(dir_ / "unchanged");
  EXPECT_EQ(m["replay"]["set"], nlohmann::json::array({"slip_scale=2"}));
  // The frame rate changes every wait: the replay leaves the recording at once and says so.
  const auto changed = vergence("replay --quiet --no-record " + file +
                                " --set frame_rate_hz=5 --out " + (dir_ / "changed").string());
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(changed.err.find("the replay left the recording at robot call"), std::string::npos)
      << changed.err;
  EXPECT_NE(changed.out.find("left the recording: answered by time from there"), std::string::npos)
      << changed.out;
  EXPECT_FALSE(metrics_of(dir_ / "changed")["replay"]["exact"].get<bool>());

  const auto typo = vergence("replay --quiet --no-record " + file +
                             " --set min_visble_features=3 --out " + (dir_ / "o").string());
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("--set min_visble_features=3: unknown key min_visble_features "
                          "(nearest: min_visible_features, initial_features)"),
            std::string::npos)
      << typo.err;
  const auto bad = vergence("replay --quiet --no-record " + file +
                            " --set frame_rate_hz=fast --out " + (dir_ / "o").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--set frame_rate_hz=fast: expected a number in [1, 100], got 'fast'"),
            std::string::npos)
      << bad.err;
  const auto on_run = vergence(
      "run --quiet --scenario corridor-round-trip --duration 1 --set "
      "fixation=sometimes --out " +
      (dir_ / "o").string());
  EXPECT_EQ(on_run.exit_code, 2);
  EXPECT_NE(on_run.err.find("--set fixation=sometimes: expected switching, track or scripted"),
            std::string::npos)
      << on_run.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "metrics.json"));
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
