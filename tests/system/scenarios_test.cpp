// System tests: whole scenarios of config/scenarios run through `vergence run` (the firmware
// core and plant in lockstep with the host pipeline, rendered cameras), asserting the claims of
// Davison & Murray 2002 as numbers from metrics.json against the simulation's ground truth.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "reference.hpp"

namespace {

namespace fs = std::filesystem;

// Where a scenario's outputs go: named by the test too, because ctest runs each test in its own
// process, in parallel with -j, and two tests may run the same scenario.
fs::path out_dir(const std::string& scenario) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::temp_directory_path() /
         ("vergence-system-" + std::string{test ? test->name() : "any"} + "-" + scenario);
}

// Where each scenario run so far wrote its outputs (once per test binary: a second test of the
// same scenario in the same process reuses the first one's run).
std::map<std::string, fs::path>& outputs() {
  static std::map<std::string, fs::path> dirs;
  return dirs;
}

// The run's recording (run.mcap) read by readers we did not write: @mcap/core through its index
// with every CRC checked, every message of every channel decoded by @foxglove/rosmsg2-
// serialization with the schema the file carries (tests/js/check_mcap.mjs). It holds what a
// replay needs (the robot's calls and both cameras' frames) and a step for every line of the
// estimated trajectory. Removed after (it is the largest output by far).
void expect_recording_reads_back(const fs::path& out) {
  const fs::path js = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";
  ASSERT_TRUE(fs::exists(js / "node_modules" / "@mcap" / "core"))
      << "run scripts/setup (npm ci in tests/js)";
  const fs::path result = out / "run.mcap.json";
  const std::string cmd = "node '" + (js / "check_mcap.mjs").string() + "' --out '" +
                          result.string() + "' '" + (out / "run.mcap").string() + "' > '" +
                          out.string() + ".node.log' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (log: " << out.string() << ".node.log)";
  std::ifstream in{result};
  const nlohmann::json files = nlohmann::json::parse(in);
  ASSERT_EQ(files.size(), 1U);
  const nlohmann::json& channels = files[0]["channels"];
  for (const char* topic :
       {"/robot/port", "/camera/left/image_raw", "/camera/right/image_raw", "/joint_states",
        "/slam/step", "/slam/pose", "/tf", "/odom", "/run/info", "/run/summary", "/slam/landmarks"})
    EXPECT_TRUE(channels.contains(topic)) << topic;
  std::ifstream tum{out / "trajectory_est.tum"};
  std::size_t lines = 0;
  for (std::string line; std::getline(tum, line);)
    if (!line.empty() && line[0] != '#') ++lines;
  if (channels.contains("/slam/step")) {
    EXPECT_EQ(channels["/slam/step"]["count"].get<std::size_t>(), lines)
        << "a recorded step for every estimated pose";
  }
  if (!::testing::Test::HasFailure()) fs::remove(out / "run.mcap");
}

// Runs one scenario (once per test binary) and returns its metrics.json.
const nlohmann::json& run(const std::string& scenario) {
  static std::map<std::string, nlohmann::json> cache;
  if (auto it = cache.find(scenario); it != cache.end()) return it->second;
  const fs::path out = out_dir(scenario);
  outputs()[scenario] = out;
  fs::remove_all(out);
  const std::string cmd = std::string{VERGENCE_EXE} + " run --quiet --seed 1 --scenario " +
                          scenario + " --out " + out.string() + " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << " (log: " << out.string() << ".log)";
  std::ifstream in{out / "metrics.json"};
  nlohmann::json j = nlohmann::json::object();
  if (in) j = nlohmann::json::parse(in);
  for (const char* f : {"report.html", "map.yaml", "trajectory_est.tum", "trajectory_gt.tum"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // Behaviour unchanged: every estimate-derived value as the reference run had it.
  vergence::test::expect_matches_reference(scenario, j);
  expect_recording_reads_back(out);
  return cache[scenario] = j;
}

double num(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) {
    ADD_FAILURE() << "metrics.json has no number '" << key << "'";
    return std::nan("");
  }
  return j[key].get<double>();
}

// The robot's NEES over the run: at least 95 % of the steps inside the single step's 95 % bound
// (chi2inv(0.95, 3) = 7.81), and the mean below the single step's 97.5 % point (9.35). The steps
// of one run are strongly correlated, so the much tighter bound of the mean of independent
// steps (robot_nees_bound_95) is reported but not asserted.
void expect_consistent(const nlohmann::json& m) {
  EXPECT_GT(num(m, "nees_steps"), 10);
  EXPECT_GE(num(m, "robot_nees_inside_95"), 0.95);
  EXPECT_LT(num(m, "mean_robot_nees"), 9.35);
}

TEST(System, CorridorRoundTripReturnsToTheOrigin) {
  const auto& m = run("corridor-round-trip");
  // §VI: back at the start after two round trips, knowing where it is within 10 cm and 2°.
  EXPECT_LT(num(m, "final_position_error_m"), 0.10);
  EXPECT_LT(num(m, "final_heading_error_rad"), 2.0 * 3.14159265 / 180.0);
  EXPECT_GT(num(m, "features_initialised"), 3);
  EXPECT_GT(num(m, "measurements"), 200);
  expect_consistent(m);
}

TEST(System, GroundTruthCorridorUncertaintyDropsAtRefixation) {
  const auto& m = run("ground-truth-corridor");
  // §IV: out and back along the row, the drift and the uncertainty grow; measuring the first
  // feature again brings both down.
  const double sigma_before = num(m, "refixation_sigma_before_m");
  const double sigma_after = num(m, "refixation_sigma_after_m");
  EXPECT_LT(sigma_after, 0.6 * sigma_before);
  EXPECT_LT(num(m, "refixation_error_after_m"), num(m, "refixation_error_before_m"));
  EXPECT_GE(num(m, "features_initialised"), 6);
  expect_consistent(m);
}

TEST(System, SelectAfterTrackingChoosesAnotherFeature) {
  const auto& m = run("select-after-tracking");
  // §V-A: after long tracking of one feature its measurement is the least uncertain of all, so
  // the choice by V_S falls on another.
  const double candidates = num(m, "final_selection_candidates");
  EXPECT_GE(candidates, 3);
  EXPECT_EQ(num(m, "final_selection_is_tracked"), 0.0);
  EXPECT_EQ(num(m, "final_selection_tracked_volume_rank"), candidates);
  expect_consistent(m);
}

TEST(System, SlowHeadSwitchesLessThanFastHead) {
  const auto& fast = run("fixation-switching");
  const auto& slow = run("fixation-switching-slow");
  // §V-B: saccades of a slow head lose more measurements, so it switches less often.
  EXPECT_GT(num(fast, "fixation_switches"), 5);
  EXPECT_LT(num(slow, "fixation_switches"), num(fast, "fixation_switches"));
  expect_consistent(fast);
  expect_consistent(slow);
}

TEST(System, KnownLandmarksAreMeasuredAndKeepTheEstimateRight) {
  const auto& m = run("known-landmarks");
  // §VII: the known landmarks enter the map when the robot comes near them, are matched and
  // used (they are never moved: zero covariance), and the estimate stays consistent.
  const YAML::Node map = YAML::LoadFile((outputs().at("known-landmarks") / "map.yaml").string());
  int known = 0;
  for (const auto& f : map["features"]) {
    if (f["kind"].as<std::string>() != "known") continue;
    ++known;
    EXPECT_GE(f["successes"].as<int>(), 3) << f["label"].as<std::string>();
    EXPECT_GE(2 * f["successes"].as<int>(), f["attempts"].as<int>())
        << f["label"].as<std::string>();
  }
  EXPECT_EQ(known, 3);
  EXPECT_LT(num(m, "final_position_error_m"), 0.10);
  expect_consistent(m);
}

TEST(System, KnownLandmarksCutTheFarEndErrorInHalf) {
  const auto& with = run("known-landmarks");
  const auto& without = run("known-landmarks-none");
  // §VII: the same plan, seed and (deliberately slippery) wheels, with and without the three
  // known landmarks: over the far end of the run the world-frame position error is at most half.
  // The baseline must have drifted for the comparison to mean anything: with known landmarks the
  // far-end error is 3-4 cm on every seed tried (1-5), and the claim holds where the baseline
  // drifts (seeds 1, 4, 5: 0.14, 0.43, 0.34 m), not where it happens not to (2, 3: 3 and 2 cm).
  const double e_with = num(with, "far_end_rms_position_error_m");
  const double e_without = num(without, "far_end_rms_position_error_m");
  EXPECT_GT(e_without, 0.05);
  EXPECT_LE(e_with, 0.5 * e_without);
  expect_consistent(with);
  expect_consistent(without);
}

TEST(System, ObstaclesArePassedOnTheRequiredSide) {
  const auto& m = run("obstacle-course");
  // §VIII: keep right of bench_1 (it is on the robot's left) and left of bench_2.
  EXPECT_EQ(num(m, "obstacle_bench_1_passed_left"), -1.0);
  EXPECT_EQ(num(m, "obstacle_bench_2_passed_left"), 1.0);
  EXPECT_GT(num(m, "obstacle_bench_1_min_distance_m"), 0.4);
  EXPECT_GT(num(m, "obstacle_bench_2_min_distance_m"), 0.4);
  expect_consistent(m);
}

}  // namespace

// Issue 18: `vergence replay` of a run's recording, with no robot and no emulator, is that run:
// every estimate-derived number of metrics.json, the estimated trajectory and the map, byte for
// byte; only the wall-clock figures differ.
TEST(System, ReplayOfCorridorRoundTripIsTheRunBitForBit) {
  const fs::path dir = out_dir("replay");
  fs::remove_all(dir);
  const std::string run_cmd = std::string{VERGENCE_EXE} +
                              " run --quiet --seed 1 --scenario corridor-round-trip --out " +
                              (dir / "run").string() + " > " + dir.string() + "-run.log 2>&1";
  ASSERT_EQ(std::system(run_cmd.c_str()), 0) << run_cmd;
  const std::string replay_cmd = std::string{VERGENCE_EXE} + " replay --quiet --no-record " +
                                 (dir / "run" / "run.mcap").string() + " --out " +
                                 (dir / "replay").string() + " > " + dir.string() +
                                 "-replay.log 2>&1";
  ASSERT_EQ(std::system(replay_cmd.c_str()), 0) << replay_cmd << " (log: " << dir << "-replay.log)";
  const auto slurp = [](const fs::path& p) {
    std::ifstream in{p, std::ios::binary};
    return std::string{std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
  };
  std::ifstream a_in{dir / "run" / "metrics.json"}, b_in{dir / "replay" / "metrics.json"};
  nlohmann::json a = nlohmann::json::parse(a_in), b = nlohmann::json::parse(b_in);
  EXPECT_TRUE(b["replay"]["exact"].get<bool>());
  b.erase("replay");  // what the replay was asked: the run has none
  for (auto* j : {&a, &b}) {
    j->erase("wall_time_s");
    j->erase("real_time_factor");
  }
  EXPECT_EQ(a, b) << "metrics.json of the run and of its replay";
  EXPECT_GT(a["measurements"].get<int>(), 200);
  for (const char* f : {"trajectory_est.tum", "trajectory_gt.tum", "map.yaml"})
    EXPECT_EQ(slurp(dir / "run" / f), slurp(dir / "replay" / f)) << f;
  EXPECT_NE(
      slurp(fs::path{dir.string() + "-replay.log"}).find("every robot call answered as recorded"),
      std::string::npos);
  // Half-way: --to ends the replay there with the first part of the whole, --from seeks there
  // and holds the rest of it.
  const auto lines = [&](const fs::path& p) {
    std::vector<std::string> out;
    std::istringstream in{slurp(p)};
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') out.push_back(line);
    return out;
  };
  const auto time_of = [](const std::string& line) { return std::stod(line); };
  const std::vector<std::string> whole = lines(dir / "replay" / "trajectory_est.tum");
  ASSERT_GT(whole.size(), 1000U);
  const double half_s = 0.5 * a["sim_time_s"].get<double>();
  char half[32];
  std::snprintf(half, sizeof half, "%.1f", half_s);
  for (const std::string option : {"--to", "--from"}) {
    const fs::path out = dir / ("replay" + option);
    const std::string cmd = std::string{VERGENCE_EXE} + " replay --quiet --no-record " +
                            (dir / "run" / "run.mcap").string() + " " + option + " " + half +
                            " --out " + out.string() + " > " + out.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::vector<std::string> part = lines(out / "trajectory_est.tum");
    ASSERT_GT(part.size(), 300U) << option;
    const double s = std::stod(half);
    if (option == "--to") {
      ASSERT_LT(part.size(), whole.size());
      EXPECT_TRUE(std::equal(part.begin(), part.end(), whole.begin()))
          << "--to: the first part of the whole replay";
      EXPECT_LT(time_of(part.back()), s + 0.1 + 1e-6) << "poses up to S (its step) only";
    } else {
      std::vector<std::string> rest;
      for (const auto& l : whole)
        if (time_of(l) >= s - 1e-9) rest.push_back(l);
      EXPECT_EQ(part, rest) << "--from: the whole replay's estimate from S on";
    }
  }
  if (!HasFailure()) fs::remove_all(dir);
}
