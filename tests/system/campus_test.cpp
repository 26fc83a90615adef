// System tests of the cooperative grid-mapping scenario (Li & Nashashibi 2012, issue #10):
// `vergence run --scenario two-vehicles-campus` runs two vehicle processes that meet over DDS
// (loopback only); the claims of the paper are asserted on metrics.json against the ground
// truth of the simulation.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "reference.hpp"

namespace {

namespace fs = std::filesystem;

struct CampusRun {
  nlohmann::json metrics = nlohmann::json::object();
  std::string stdout_text;
  std::string stderr_text;
  fs::path out;
};

std::string slurp(const fs::path& p) {
  std::ifstream in{p};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the scenario once per test process (with its progress lines, seed 1).
const CampusRun& campus() {
  static CampusRun r;
  static bool done = false;
  if (done) return r;
  done = true;
  // One folder per test (ctest runs each in its own process, maybe in parallel), replaced by
  // the next run and kept for a look after a failure.
  r.out = fs::temp_directory_path() /
          ("vergence-system-campus-" +
           std::string{::testing::UnitTest::GetInstance()->current_test_info()->name()});
  fs::remove_all(r.out);
  const std::string cmd = std::string{VERGENCE_EXE} +
                          " run --seed 1 --scenario two-vehicles-campus --out " + r.out.string() +
                          " > " + r.out.string() + ".out 2> " + r.out.string() + ".err";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << " (stderr: " << r.out.string() << ".err)";
  r.stdout_text = slurp(r.out.string() + ".out");
  r.stderr_text = slurp(r.out.string() + ".err");
  std::ifstream in{r.out / "metrics.json"};
  if (in) r.metrics = nlohmann::json::parse(in);
  vergence::test::expect_matches_reference("two-vehicles-campus", r.metrics);
  return r;
}

double num(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) {
    ADD_FAILURE() << "metrics.json has no number '" << key << "'";
    return std::nan("");
  }
  return j[key].get<double>();
}

TEST(SystemCampus, MergingConvergesWithinTwoCellsAndOneDegreeOfTheTruth) {
  const auto& m = campus().metrics;
  // The GPS prior is off by the difference of the two biases (about 17 m); the dynamic GA
  // brings the relative pose of the maps to within two cells (0.25 m each) and 1°, and keeps it.
  EXPECT_GT(num(m, "merge_prior_translation_error_m"), 5.0);
  EXPECT_LE(num(m, "merge_translation_error_m"), 2 * 0.25);
  EXPECT_LE(num(m, "merge_rotation_error_rad"), 3.14159265358979 / 180.0);
  const double converged = num(m, "merge_converged_after_s");
  EXPECT_GE(converged, 0.0);
  EXPECT_LT(converged, num(m, "sim_time_s"));
  // The other vehicle, merging the overtaking one's longer map into its own, too.
  const auto& b = m["vehicles"]["b"];
  EXPECT_LE(num(b, "merge_translation_error_m"), 2 * 0.25);
  EXPECT_LE(num(b, "merge_rotation_error_rad"), 3.14159265358979 / 180.0);
}

TEST(SystemCampus, CooperationRaisesMovingObjectRecallInTheOvertakingScene) {
  const auto& m = campus().metrics;
  // Recall counts the pedestrians a laser sees: cooperating, a vehicle is asked about those
  // that only the other sees too, and finds them.
  const auto& a = m["vehicles"]["a"];
  EXPECT_GT(num(a, "pedestrian_observations_coop"), num(a, "pedestrian_observations"));
  EXPECT_GE(num(m, "moving_objects_recall_coop"), 0.8);
  EXPECT_GE(num(m, "moving_objects_recall_single"), 0.8);
  // The pedestrian that the slower vehicle hides from the overtaking one: found only through
  // the other vehicle.
  EXPECT_GE(num(m, "overtaking_hidden_observations"), 5);
  EXPECT_LE(num(m, "overtaking_hidden_recall_single"), 0.1);
  EXPECT_GE(num(m, "overtaking_hidden_recall_coop"), 0.5);
  // Four detections in five were walls before (issue #19); both alone and fused now at least
  // four in five are movers.
  EXPECT_GE(num(m, "moving_objects_precision_single"), 0.8);
  EXPECT_GE(num(m, "moving_objects_precision_coop"), 0.8);
}

// Issue #19's bar, over seeds 1-10 (`vergence run --seeds`): moving objects with precision and
// recall of at least 0.8 on every seed and in the mean, and every merge within two cells and 1°.
TEST(SystemCampus, OverTenSeedsMovingObjectsAndTheMergeHoldTheBar) {
  const fs::path out = fs::temp_directory_path() / "vergence-system-campus-seeds";
  fs::remove_all(out);
  const std::string cmd = std::string{VERGENCE_EXE} +
                          " run --seeds 1-10 --quiet --no-record --scenario two-vehicles-campus "
                          "--out " +
                          out.string() + " > " + out.string() + ".out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (log: " << out.string() << ".out)";
  std::ifstream in{out / "metrics.json"};
  const nlohmann::json m = nlohmann::json::parse(in);
  ASSERT_EQ(m["per_seed"].size(), 10U);
  for (const auto& row : m["per_seed"]) {
    SCOPED_TRACE("seed " + row["seed"].dump());
    for (const char* k : {"moving_objects_precision_coop", "moving_objects_recall_coop",
                          "moving_objects_precision_single", "moving_objects_recall_single"})
      EXPECT_GE(num(row, k), 0.8) << k;
    EXPECT_TRUE(row["merge_within_tolerance"].get<bool>());
    EXPECT_LE(num(row, "merge_translation_error_m"), 2 * 0.25);
    EXPECT_LE(num(row, "merge_rotation_error_rad"), 3.14159265358979 / 180.0);
    EXPECT_TRUE(fs::exists(out / row["out"].get<std::string>() / "report.html"));
  }
  EXPECT_EQ(m["merges_within_tolerance"].get<int>(), 10);
  EXPECT_GE(num(m["mean"], "moving_objects_precision_coop"), 0.8);
  EXPECT_GE(num(m["mean"], "moving_objects_recall_coop"), 0.8);
  const std::string report = slurp(out / "report.html");
  EXPECT_NE(report.find("seed-10/report.html"), std::string::npos);
  EXPECT_NE(report.find("<th>mean</th>"), std::string::npos);
  EXPECT_NE(slurp(out.string() + ".out").find("10 of 10 merges within two cells"),
            std::string::npos);
}

TEST(SystemCampus, WritesMapsBeforeAndAfterMergingAReportAndProgress) {
  const CampusRun& r = campus();
  for (const char* f : {"metrics.json", "report.html", "vehicle-a-local.yaml",
                        "vehicle-a-local.pgm", "vehicle-a-merged.yaml", "vehicle-a-merged.pgm",
                        "vehicle-b-local.yaml", "vehicle-b-merged.yaml"})
    EXPECT_TRUE(fs::exists(r.out / f)) << f;
  const std::string report = slurp(r.out / "report.html");
  EXPECT_NE(report.find("data:image/png;base64,"), std::string::npos);  // the overlays
  EXPECT_NE(report.find("<svg"), std::string::npos);                    // the detections
  // Both vehicle processes report progress on stderr; the summary goes to stdout.
  EXPECT_NE(r.stderr_text.find("run[a]: t ="), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("run[b]: t ="), std::string::npos);
  EXPECT_NE(r.stdout_text.find("run: two-vehicles-campus done"), std::string::npos);
  // Every DDS message between them was valid.
  for (const char* v : {"a", "b"}) {
    const auto& d = r.metrics["vehicles"][v]["dds_dropped"];
    EXPECT_EQ(d["maps"].get<int>() + d["poses"].get<int>() + d["objects"].get<int>(), 0) << v;
  }
}

// Each vehicle's recording (vehicle-<name>.mcap) replayed alone, with no DDS and no other
// process, gives that vehicle's run again bit for bit: its results file (but for the wall time)
// and every map and overlay. Both replayed together give the run's metrics again. The
// recordings read with readers we did not write (tests/js/check_mcap.mjs: @mcap/core's indexed
// reader with its CRCs, every message decoded with the schema text the file carries).
TEST(SystemCampus, EachVehiclesReplayIsItsRunBitForBit) {
  const CampusRun& r = campus();
  const std::vector<std::string> files = {"local.pgm",          "local.yaml",       "merged.pgm",
                                          "merged.yaml",        "received.pgm",     "received.yaml",
                                          "overlay-before.png", "overlay-after.png"};
  const auto without_wall = [](const fs::path& p) {
    std::ifstream in{p};
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object()) j.erase("wall_time_s");
    return j;
  };
  for (const std::string v : {"a", "b"}) {
    SCOPED_TRACE("vehicle " + v);
    const fs::path mcap = r.out / ("vehicle-" + v + ".mcap");
    ASSERT_TRUE(fs::exists(mcap)) << "each vehicle records its own run";
    const fs::path dir = r.out.string() + "-replay-" + v;
    fs::remove_all(dir);
    const std::string cmd = std::string{VERGENCE_EXE} + " replay --quiet " + mcap.string() +
                            " --out " + dir.string() + " > " + dir.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (log: " << dir << ".log)";
    const nlohmann::json run = without_wall(r.out / ("vehicle-" + v + ".json"));
    ASSERT_TRUE(run.is_object());
    EXPECT_EQ(run, without_wall(dir / ("vehicle-" + v + ".json")))
        << "vehicle-" << v << ".json of the run and of its replay";
    for (const auto& f : files) {
      const std::string name = "vehicle-" + v + "-" + f;
      EXPECT_EQ(slurp(r.out / name), slurp(dir / name)) << name;
    }
    EXPECT_FALSE(fs::exists(dir / "metrics.json")) << "one vehicle: no run metrics";
    EXPECT_NE(slurp(dir.string() + ".log").find("give both recordings"), std::string::npos);
    // The replay's own recording, and the run's, read by the external readers.
    const fs::path js = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";
    const fs::path result = dir / "check.json";
    const std::string check = "node '" + (js / "check_mcap.mjs").string() + "' --out '" +
                              result.string() + "' '" + mcap.string() + "' '" +
                              (dir / ("vehicle-" + v + ".mcap")).string() + "' > '" + dir.string() +
                              ".node.log' 2>&1";
    ASSERT_EQ(std::system(check.c_str()), 0) << check << " (log: " << dir << ".node.log)";
    std::ifstream in{result};
    const nlohmann::json checked = nlohmann::json::parse(in);
    ASSERT_EQ(checked.size(), 2U);
    for (const auto& file : checked) {
      const auto& ch = file["channels"];
      for (const std::string& topic :
           {"/" + v + "/input", "/" + v + "/peer_exchange", "/" + v + "/scan", "/" + v + "/step",
            "/" + v + "/summary", "/" + v + "/odom", "/" + v + "/gps/fix"})
        EXPECT_TRUE(ch.contains(topic)) << topic;
      // The GPS as a stock ROS consumer reads it: a fix near the scenario's datum (its bias and
      // noise are metres, 1e-4 degree), with its stated covariance.
      if (ch.contains("/" + v + "/gps/fix")) {
        const auto& fix = ch["/" + v + "/gps/fix"];
        EXPECT_EQ(fix["schema"], "sensor_msgs/msg/NavSatFix");
        EXPECT_NEAR(fix["first"]["latitude"].get<double>(), 48.837, 5e-4);
        EXPECT_NEAR(fix["first"]["longitude"].get<double>(), 2.104, 5e-4);
        EXPECT_EQ(fix["first"]["position_covariance_type"].get<int>(), 2);
        EXPECT_EQ(fix["first"]["status"]["status"].get<int>(), 0);
      }
      if (file.contains("metadata")) {
        bool datum = false;
        for (const auto& m : file["metadata"])
          if (m["name"] == "vergence.run")
            datum = m["metadata"].value("datum_latitude_deg", "") == "48.837000000000003";
        EXPECT_TRUE(datum) << "the datum of /" << v << "/gps/fix, exactly, in vergence.run";
      }
      if (ch.contains("/" + v + "/peer_exchange")) {
        EXPECT_EQ(ch["/" + v + "/peer_exchange"]["count"].get<int>(), 44)
            << "an exchange every 0.5 s of the 22 s";
      }
    }
    for (const auto& [topic, c] : checked[0]["channels"].items()) {
      ASSERT_TRUE(checked[1]["channels"].contains(topic)) << topic << ": the replay records it too";
      EXPECT_EQ(c["schema"], checked[1]["channels"][topic]["schema"]) << topic;
      EXPECT_EQ(c["count"], checked[1]["channels"][topic]["count"]) << topic;
    }
    if (!HasFailure()) fs::remove_all(dir);
  }
  // Both: the run's metrics.json again.
  const fs::path both = r.out.string() + "-replay-both";
  fs::remove_all(both);
  const std::string cmd = std::string{VERGENCE_EXE} + " replay --quiet --no-record " +
                          (r.out / "vehicle-a.mcap").string() + " " +
                          (r.out / "vehicle-b.mcap").string() + " --out " + both.string() + " > " +
                          both.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  nlohmann::json a = r.metrics;
  std::ifstream in{both / "metrics.json"};
  nlohmann::json b = nlohmann::json::parse(in);
  for (auto* j : {&a, &b}) {
    j->erase("wall_time_s");
    for (const char* v : {"a", "b"})
      (*j)["vehicles"][v].erase("wall_time_s");
  }
  EXPECT_EQ(a, b) << "metrics.json of the run and of the replay of both vehicles";
  EXPECT_TRUE(fs::exists(both / "report.html"));
  if (!HasFailure()) fs::remove_all(both);

  // A window, a pace and a changed option, as the vision replay takes them: the vehicle drives
  // 0 to 5 s (51 scans), the new recording holds 2 s on, paced to the recorded time (3 s of it:
  // the replay alone takes well under one), and says what it was.
  const fs::path window = r.out.string() + "-replay-window";
  fs::remove_all(window);
  const auto start = std::chrono::steady_clock::now();
  const std::string windowed = std::string{VERGENCE_EXE} + " replay --quiet " +
                               (r.out / "vehicle-a.mcap").string() + " --out " + window.string() +
                               " --from 2 --to 5 --realtime --set merge_unknown_value=0.3 > " +
                               window.string() + ".log 2>&1";
  ASSERT_EQ(std::system(windowed.c_str()), 0) << windowed << " (log: " << window << ".log)";
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.5)
      << "--realtime paces 2 s to 5 s";
  EXPECT_EQ(without_wall(window / "vehicle-a.json")["scans"].get<int>(), 51);
  const fs::path js = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";
  const std::string check =
      "node '" + (js / "check_mcap.mjs").string() + "' --out '" + (window / "check.json").string() +
      "' '" + (window / "vehicle-a.mcap").string() + "' > '" + window.string() + ".node.log' 2>&1";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  std::ifstream checked_in{window / "check.json"};
  const nlohmann::json checked = nlohmann::json::parse(checked_in);
  const auto& scan = checked[0]["channels"]["/a/scan"];
  EXPECT_EQ(scan["count"].get<int>(), 31) << "2 s to 5 s, both ends";
  EXPECT_EQ(scan["first"]["header"]["stamp"]["sec"].get<int>(), 2);
  std::map<std::string, std::string> meta;
  for (const auto& m : checked[0]["metadata"])
    if (m["name"] == "vergence.run") meta = m["metadata"].get<std::map<std::string, std::string>>();
  EXPECT_EQ(meta["from_s"], "2");
  EXPECT_EQ(meta["to_s"], "5");
  EXPECT_EQ(meta["set"], "merge_unknown_value=0.3");
  if (!HasFailure()) fs::remove_all(window);
}

// `vergence grid slam` on data we did not make by hand: vehicle a's recording (its
// sensor_msgs/LaserScan and nav_msgs/Odometry), and the same log written as CARMEN. Both give
// the same map and path, and the path follows the truth: a drives straight ahead at 5 m/s, so in
// its start frame it is at (5 t, 0). Then `vergence grid merge-logs` of both vehicles' logs.
TEST(SystemCampus, TheGridSlamOfTheVehiclesRecordingsFollowsTheTruthAndMergesTheirMaps) {
  const CampusRun& r = campus();
  const fs::path dir = r.out.string() + "-grid-slam";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string exe = std::string{VERGENCE_EXE} + " grid slam --resolution 0.25 ";
  const std::string from_mcap = exe + (r.out / "vehicle-a.mcap").string() + " --out " +
                                (dir / "mcap").string() + " --write-carmen " +
                                (dir / "a.log").string() + " > " + dir.string() + "/mcap.log 2>&1";
  ASSERT_EQ(std::system(from_mcap.c_str()), 0) << from_mcap;
  const std::string from_carmen = exe + (dir / "a.log").string() + " --out " +
                                  (dir / "carmen").string() + " > " + dir.string() +
                                  "/carmen.log 2>&1";
  ASSERT_EQ(std::system(from_carmen.c_str()), 0) << from_carmen;
  const auto poses = [](const fs::path& tum) {
    std::vector<std::string> lines;
    std::istringstream in{slurp(tum)};
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') lines.push_back(line);
    return lines;
  };
  const auto mcap = poses(dir / "mcap" / "trajectory.tum");
  const auto carmen = poses(dir / "carmen" / "trajectory.tum");
  ASSERT_EQ(mcap.size(), 221U) << "one pose per scan, 0 to 22 s";
  EXPECT_EQ(mcap, carmen) << "both formats, the same path";
  EXPECT_EQ(slurp(dir / "mcap" / "map.pgm"), slurp(dir / "carmen" / "map.pgm"));
  double worst = 0.0;
  for (const auto& line : mcap) {
    std::istringstream in{line};
    double t = 0, x = 0, y = 0;
    in >> t >> x >> y;
    worst = std::max(worst, std::hypot(x - 5.0 * t, y));
  }
  EXPECT_LT(worst, 1.0) << "the scan-matched path against the truth (m)";
  std::ifstream in{dir / "mcap" / "metrics.json"};
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["format"], "mcap");
  EXPECT_EQ(m["laser"], "/a/scan");
  EXPECT_EQ(m["odometry_messages"].get<int>(), 221);
  EXPECT_NEAR(m["path_length_m"].get<double>(), 110.0, 1.0);
  EXPECT_NE(slurp(dir / "mcap" / "report.html").find("data:image/png;base64,"), std::string::npos);
  EXPECT_GT(m["gps"]["track_poses"].get<int>(), 100) << "the GPS EKF on the log's NavSatFix";

  // Both vehicles' logs, one map: b's start (W x -2, z 5) seen from a's (x 2, z -15), both
  // heading along z, is (20, -4, 0) in the grid frame (x = W's z, y = W's x). The prior comes from
  // the two GPS tracks, off by the difference of the biases (17 m), as in the paper.
  const std::string merge = std::string{VERGENCE_EXE} + " grid merge-logs --resolution 0.25 " +
                            (r.out / "vehicle-a.mcap").string() + " " +
                            (r.out / "vehicle-b.mcap").string() + " --out " +
                            (dir / "merge").string() + " > " + dir.string() + "/merge.log 2>&1";
  ASSERT_EQ(std::system(merge.c_str()), 0) << merge;
  std::ifstream merged_in{dir / "merge" / "merge.json"};
  const nlohmann::json j = nlohmann::json::parse(merged_in);
  EXPECT_EQ(j["prior_from"], "gps");
  EXPECT_GT(std::hypot(j["prior"]["x"].get<double>() - 20.0, j["prior"]["y"].get<double>() + 4.0),
            5.0)
      << "the GPS prior is far off";
  EXPECT_LE(std::hypot(j["x"].get<double>() - 20.0, j["y"].get<double>() + 4.0), 2 * 0.25);
  EXPECT_LE(std::abs(j["theta"].get<double>()), 3.14159265358979 / 180.0);
  for (const char* f : {"merged.yaml", "merged.pgm", "map-a.yaml", "map-b.yaml", "overlay.png"})
    EXPECT_TRUE(fs::exists(dir / "merge" / f)) << f;
  if (!HasFailure()) fs::remove_all(dir);
}

// `vergence run --set` on a cooperative-grid scenario: checked once in the parent (a bad value
// starts no process), then read by both vehicle processes, and kept in their recordings.
TEST(SystemCampus, SettingsReachBothVehiclesAndTheirRecordings) {
  const fs::path dir =
      fs::temp_directory_path() / ("vergence-campus-set-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string bad = std::string{VERGENCE_EXE} +
                          " run --quiet --scenario two-vehicles-campus --set slam.prob_hit=0.3 "
                          "--out " +
                          (dir / "bad").string() + " 2> " + dir.string() + ".err";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
  EXPECT_NE(slurp(dir.string() + ".err")
                .find("--set slam.prob_hit=0.3: expected a number in [0.51, 0.99], got '0.3'"),
            std::string::npos)
      << slurp(dir.string() + ".err");
  EXPECT_FALSE(fs::exists(dir / "bad" / "vehicle-a.json"));
  const std::string cmd = std::string{VERGENCE_EXE} +
                          " run --quiet --scenario two-vehicles-campus --set duration_s=1 "
                          "--set merge_unknown_value=0.2 --out " +
                          (dir / "out").string() + " > " + dir.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (log: " << dir << ".log)";
  for (const char* v : {"a", "b"}) {
    std::ifstream in{dir / "out" / ("vehicle-" + std::string{v} + ".json")};
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    ASSERT_TRUE(j.is_object()) << v;
    EXPECT_EQ(j["scans"].get<int>(), 11) << v << ": 0 to 1 s";
  }
  const fs::path js = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";
  const std::string check = "node '" + (js / "check_mcap.mjs").string() + "' --out '" +
                            (dir / "check.json").string() + "' '" +
                            (dir / "out" / "vehicle-b.mcap").string() + "' > '" + dir.string() +
                            ".node.log' 2>&1";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  std::ifstream checked_in{dir / "check.json"};
  const nlohmann::json checked = nlohmann::json::parse(checked_in);
  std::string set;
  for (const auto& m : checked[0]["metadata"])
    if (m["name"] == "vergence.run") set = m["metadata"].value("set", "");
  EXPECT_EQ(set, "duration_s=1\nmerge_unknown_value=0.2");
  if (!HasFailure()) {
    fs::remove_all(dir);
    fs::remove(dir.string() + ".err");
    fs::remove(dir.string() + ".log");
    fs::remove(dir.string() + ".node.log");
  }
}

TEST(SystemCampus, ABadScenarioFileIsAClearErrorBeforeAnyProcessStarts) {
  const fs::path dir =
      fs::temp_directory_path() / ("vergence-campus-bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream{dir / "bad.yaml"} << "kind: cooperative-grid\nname: bad\nworld: w.yaml\n"
                                     "vehicles: []\n";
  const std::string cmd = std::string{VERGENCE_EXE} + " run --quiet --scenario " +
                          (dir / "bad.yaml").string() + " --out " + (dir / "out").string() +
                          " 2> " + (dir / "err").string();
  const int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  const std::string err = slurp(dir / "err");
  EXPECT_NE(
      err.find("bad.yaml:4: expected a list of exactly two vehicles, got a list of 0 (vehicles)"),
      std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "metrics.json"));
  fs::remove_all(dir);
}

}  // namespace
