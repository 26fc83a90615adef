// Scenario files: every file in config/scenarios loads and points at files that exist; bad
// files are refused with the key named.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

#include "vergence/scenario/scenario.hpp"

namespace vergence::scenario {
namespace {

const std::string kMinimal =
    "name: t\nworld: w.yaml\nrobot: r.yaml\nhead_geometry: h.yaml\nplan: p.yaml\n";

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "/x/s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, PathsAreRelativeToTheFile) {
  const Scenario s = parse_scenario(kMinimal, "/cfg/scenarios/t.yaml");
  EXPECT_EQ(s.world, std::filesystem::path{"/cfg/scenarios/w.yaml"});
  EXPECT_EQ(s.fixation, FixationPolicy::switching);
  EXPECT_FALSE(s.set_head_limits);
}

// Every problem is "FILE:LINE: what was expected, got what (key.path)", the common YAML reader's
// form: the key is named, the expectation said and the bad value shown.
TEST(Scenario, ErrorsNameTheKey) {
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  EXPECT_TRUE(has(error_of("name: t\n"), "/x/s.yaml:1: missing; expected a path to a file (world)"))
      << error_of("name: t\n");
  const std::string fixation = error_of(kMinimal + "fixation: sometimes\n");
  EXPECT_TRUE(has(fixation,
                  "/x/s.yaml:6: expected switching, track or scripted, got 'sometimes' (fixation)"))
      << fixation;
  const std::string nan = error_of(kMinimal + "frame_rate_hz: .nan\n");
  EXPECT_TRUE(has(nan, ":6: expected a number in [1, 100], got '.nan' (frame_rate_hz)")) << nan;
  const std::string zero = error_of(kMinimal + "frame_rate_hz: 0\n");
  EXPECT_TRUE(has(zero, ":6: expected a number in [1, 100], got '0' (frame_rate_hz)")) << zero;
  const std::string colour = error_of(kMinimal + "colour: red\n");
  EXPECT_TRUE(has(colour, ":6: unknown key; expected one of: name, description, world")) << colour;
  EXPECT_TRUE(has(colour, "(colour)")) << colour;
  const std::string limits = error_of(kMinimal + "head_limits: {max_velocity_rad_s: 1}\n");
  EXPECT_TRUE(has(limits,
                  "needs max_velocity_rad_s and max_accel_rad_s2"
                  " (head_limits.max_accel_rad_s2)"))
      << limits;
  EXPECT_EQ(error_of("[1, 2").rfind("/x/s.yaml", 0), 0U) << error_of("[1, 2");
  EXPECT_TRUE(has(error_of("[1, 2"), "not valid YAML")) << error_of("[1, 2");
  const std::string scripted = error_of(kMinimal + "fixation: scripted\n");
  EXPECT_TRUE(has(scripted, ":6: missing; fixation: scripted needs a script")) << scripted;
  EXPECT_TRUE(has(scripted, "(script)")) << scripted;
  const std::string script = error_of(kMinimal + "script: [a, b]\n");
  EXPECT_TRUE(has(script, "expected a list of landmark labels (one plan leg), got 'a' (script[0])"))
      << script;
  const std::string known = error_of(kMinimal + "known_landmarks: {a: 1}\n");
  EXPECT_TRUE(has(known, ":6: expected a list of landmark labels, got a map (known_landmarks)"))
      << known;
  const std::string count = error_of(kMinimal + "min_visible_features: 2.5\n");
  EXPECT_TRUE(has(count, "expected an integer in [1, 20], got '2.5' (min_visible_features)"))
      << count;
  const std::string prior = error_of(kMinimal + "prior_landmarks: [{label: a, sigma_m: -1}]\n");
  EXPECT_TRUE(has(prior, "expected a number in [0, 10], got '-1' (prior_landmarks[0].sigma_m)"))
      << prior;
}

// --set key=value: the file's value replaced before the file is read, with the file's checks.
TEST(Scenario, SettingsReplaceTheFilesValuesAndAreCheckedAsTheFileIs) {
  const std::vector<Setting> set{parse_setting("min_visible_features=3"),
                                 parse_setting("fixation=track"),
                                 parse_setting("snapshot_times_s=[10, 20]"),
                                 parse_setting("head_limits.max_velocity_rad_s=2"),
                                 parse_setting("head_limits.max_accel_rad_s2=40"),
                                 parse_setting("odometry_noise.rotation_fraction=0.2")};
  const Scenario s = parse_scenario(kMinimal + "min_visible_features: 2\n", "/x/s.yaml", set);
  EXPECT_EQ(s.min_visible_features, 3);
  EXPECT_EQ(s.fixation, FixationPolicy::track);
  EXPECT_EQ(s.snapshot_times_s, (std::vector<double>{10, 20}));
  EXPECT_TRUE(s.set_head_limits);
  EXPECT_EQ(s.head_max_velocity_rad_s, 2.0);
  EXPECT_EQ(s.head_max_accel_rad_s2, 40.0);
  ASSERT_TRUE(s.odometry_rotation_fraction.has_value());
  EXPECT_EQ(*s.odometry_rotation_fraction, 0.2);
  EXPECT_EQ(set[3].text(), "head_limits.max_velocity_rad_s=2");

  const auto error = [](const std::string& setting) {
    try {
      parse_scenario(kMinimal, "/x/s.yaml", {parse_setting(setting)});
    } catch (const ScenarioError& e) {
      return std::string{e.what()};
    }
    return std::string{};
  };
  EXPECT_EQ(error("min_visble_features=3"),
            "--set min_visble_features=3: unknown key min_visble_features (nearest: "
            "min_visible_features, initial_features)");
  EXPECT_EQ(error("min_visible_features=many"),
            "--set min_visible_features=many: expected an integer in [1, 20], got 'many'");
  EXPECT_EQ(error("fixation=sometimes"),
            "--set fixation=sometimes: expected switching, track or scripted, got 'sometimes'");
  EXPECT_EQ(error("snapshot_times_s=[1, x]"),
            "--set snapshot_times_s=[1, x]: expected a number in [0, 86400], got 'x' "
            "(snapshot_times_s[1])");
  EXPECT_NE(error("head_limits.max_velocity_rad_s=2")
                .find("--set head_limits.max_velocity_rad_s=2: missing; head_limits needs"),
            std::string::npos)
      << error("head_limits.max_velocity_rad_s=2");
  EXPECT_NE(error("head_limits.speed=2")
                .find("unknown key head_limits.speed (valid: head_limits.max_accel_rad_s2, "
                      "head_limits.max_velocity_rad_s)"),
            std::string::npos)
      << error("head_limits.speed=2");
  EXPECT_EQ(error("slip_scale="), "--set slip_scale=: no value; give one (slip_scale=VALUE)");
  for (const char* bad : {"min_visible_features", "=3"}) {
    try {
      (void)parse_setting(bad);
      ADD_FAILURE() << bad << " was taken";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string{e.what()}.find(std::string{"--set "} + bad + ": "), std::string::npos)
          << e.what();
    }
  }
  // A problem of the file itself is still the file's.
  const std::string file = error_of(kMinimal + "frame_rate_hz: 0\n");
  EXPECT_NE(file.find("/x/s.yaml:6:"), std::string::npos) << file;
}

TEST(Scenario, SlipScaleAndOdometryNoise) {
  const Scenario plain = parse_scenario(kMinimal, "/cfg/scenarios/t.yaml");
  EXPECT_EQ(plain.slip_scale, 1.0);
  EXPECT_FALSE(plain.odometry_translation_fraction);
  const Scenario s =
      parse_scenario(kMinimal +
                         "slip_scale: 6\nodometry_noise: {translation_fraction: 0.3, "
                         "rotation_per_m_rad: 0.2}\n",
                     "/cfg/scenarios/t.yaml");
  EXPECT_EQ(s.slip_scale, 6.0);
  ASSERT_TRUE(s.odometry_translation_fraction);
  EXPECT_EQ(*s.odometry_translation_fraction, 0.3);
  EXPECT_FALSE(s.odometry_rotation_fraction);
  EXPECT_EQ(*s.odometry_rotation_per_m_rad, 0.2);
  EXPECT_NE(error_of(kMinimal + "slip_scale: -1\n")
                .find("expected a number in [0, 100], got '-1' (slip_scale)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: {spin: 1}\n")
                .find("unknown key; expected one of: translation_fraction, rotation_fraction, "
                      "rotation_per_m_rad (odometry_noise.spin)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: {translation_fraction: 3}\n")
                .find("expected a number in [0, 1], got '3' (odometry_noise.translation_fraction)"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: 0.1\n")
                .find("expected a map {translation_fraction, rotation_fraction, "
                      "rotation_per_m_rad}, got '0.1' (odometry_noise)"),
            std::string::npos);
}

TEST(Scenario, EveryShippedScenarioLoads) {
  const std::filesystem::path dir = std::filesystem::path{VERGENCE_CONFIG_DIR} / "scenarios";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator{dir}) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    if (scenario_kind(e.path()) == "cooperative-grid") continue;  // campus_scenario_test.cpp
    const Scenario s = load_scenario(e.path());
    EXPECT_EQ(s.name, e.path().stem().string());
    for (const auto& f : {s.world, s.robot, s.head_geometry, s.plan})
      EXPECT_TRUE(std::filesystem::exists(f)) << f;
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(Scenario, EveryShippedScenarioPassesTheCrossReferenceChecks) {
  const std::filesystem::path dir = std::filesystem::path{VERGENCE_CONFIG_DIR} / "scenarios";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator{dir}) {
    if (e.path().extension() != ".yaml" || scenario_kind(e.path()) == "cooperative-grid") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(static_cast<void>(load_checked_scenario(e.path())));
    ++n;
  }
  EXPECT_GE(n, 1);
}

// A scenario and a plan of its own in a scratch folder, with the shipped world, robot and head.
class CrossReferences : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("vergence-xref-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The obstacle course's scenario, with `extra` lines appended and `world` as its world.
  std::filesystem::path scenario(const std::string& extra,
                                 const std::string& world = "worlds/corridor.yaml") const {
    const std::string cfg = VERGENCE_CONFIG_DIR;
    std::ofstream{dir_ / "s.yaml"} << "name: s\n"
                                   << "world: " << cfg << "/" << world << "\n"
                                   << "robot: " << cfg << "/robot/default.yaml\n"
                                   << "head_geometry: " << cfg << "/robot/head-geometry.yaml\n"
                                   << "plan: p.yaml\n"
                                   << extra;
    return dir_ / "s.yaml";
  }
  void plan(const std::string& rules) const {
    std::ofstream{dir_ / "p.yaml"} << "waypoints: [[0.0, 16.5]]\nrules:\n" << rules;
  }
  std::string error_of(const std::filesystem::path& file) const {
    try {
      static_cast<void>(load_checked_scenario(file));
    } catch (const std::exception& e) {
      return e.what();
    }
    return "no error";
  }

  std::filesystem::path dir_;
};

TEST_F(CrossReferences, ATypoInARuleLabelIsRefusedWithFileLineAndNearestName) {
  // The case: `of: bench1` named no landmark, the rule never acted and the robot drove
  // past the bench on the wrong side.
  plan("  - {keep: right, of: bench_1, clearance_m: 0.9}\n  - {keep: left, of: bench1}\n");
  const std::string e = error_of(scenario("obstacles: [bench_1, bench_2]\n"));
  EXPECT_NE(e.find((dir_ / "p.yaml").string() + ":4: rules[1].of: 'bench1' names no landmark"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("corridor.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("nearest: bench_1, bench_2"), std::string::npos) << e;
}

TEST_F(CrossReferences, ARuleOnALandmarkThatIsNoObstacleOfTheScenarioIsRefused) {
  // bench_2 is a landmark of the world, but the scenario does not hand it to the navigator.
  plan("  - {keep: right, of: bench_1}\n  - {keep: left, of: bench_2}\n");
  const std::string e = error_of(scenario("obstacles: [bench_1]\n"));
  EXPECT_NE(e.find((dir_ / "p.yaml").string() +
                   ":4: rules[1].of: 'bench_2' is not one of the "
                   "obstacles of " +
                   (dir_ / "s.yaml").string()),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("obstacles: [bench_2]"), std::string::npos) << e;
}

TEST_F(CrossReferences, EveryLabelOfTheScenarioNamesALandmark) {
  plan("");
  struct Case {
    std::string extra;
    std::string expected;
  };
  const Case cases[] = {
      {"known_landmarks: [target_a, target_d]\n", ":6: known_landmarks[1]: 'target_d'"},
      {"obstacles: [bench_3]\n", ":6: obstacles[0]: 'bench_3'"},
      {"prior_landmarks:\n  - {label: target_b}\n  - {label: trget_c}\n",
       ":8: prior_landmarks[1].label: 'trget_c'"},
      {"fixation: scripted\nscript:\n  - [f01, f02]\n  - [f03, f4]\n", ":9: script[1][1]: 'f4'"},
      {"refixate: f13\n", ":6: refixate: 'f13'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.extra);
    const std::string e = error_of(scenario(c.extra));
    EXPECT_NE(e.find((dir_ / "s.yaml").string() + c.expected + " names no landmark of the world"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("nearest: "), std::string::npos) << e;
  }
}

TEST_F(CrossReferences, FilesTheScenarioNamesMustExistAndAreNamedWithTheirLine) {
  plan("");
  const std::string e = error_of(scenario("", "worlds/coridor.yaml"));
  EXPECT_NE(e.find((dir_ / "s.yaml").string() + ":2: world: '" + VERGENCE_CONFIG_DIR +
                   "/worlds/coridor.yaml' does not exist"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("nearest: corridor.yaml"), std::string::npos) << e;
  std::ofstream{dir_ / "s2.yaml"} << "name: s\nworld: w.yaml\nrobot: r.yaml\n"
                                     "head_geometry: h.yaml\nplan: sub\n";
  std::filesystem::create_directories(dir_ / "sub");
  std::ofstream{dir_ / "w.yaml"} << "x: 1\n";
  std::ofstream{dir_ / "r.yaml"} << "x: 1\n";
  std::ofstream{dir_ / "h.yaml"} << "x: 1\n";
  const std::string folder = error_of(dir_ / "s2.yaml");
  EXPECT_NE(folder.find(":5: plan: '" + (dir_ / "sub").string() + "' is not a regular file"),
            std::string::npos)
      << folder;
}

TEST_F(CrossReferences, NonRegularAndHugeScenarioFilesAreRefusedWithoutReading) {
  const auto error = [](const std::filesystem::path& p) {
    try {
      static_cast<void>(read_scenario_file(p));
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("/dev/zero").find("/dev/zero: the scenario file is a character device"),
            std::string::npos)
      << error("/dev/zero");
  const std::filesystem::path fifo = dir_ / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error(fifo).find("is a FIFO, not a regular file"), std::string::npos) << error(fifo);
  std::ofstream{dir_ / "big.yaml"} << std::string(2U << 20U, '#');
  EXPECT_NE(error(dir_ / "big.yaml").find("is 2 MiB; files of this kind are at most 1 MiB"),
            std::string::npos)
      << error(dir_ / "big.yaml");
}

#ifdef VERGENCE_EXE
TEST_F(CrossReferences, VergenceRunRefusesATypoBeforeItStartsWithExit2) {
  plan("  - {keep: right, of: bench1}\n");
  const std::filesystem::path s = scenario("obstacles: [bench_1]\n");
  const app::testing::CliResult r = app::testing::run_cli(
      VERGENCE_EXE, "run --quiet --scenario " + s.string() + " --out " + (dir_ / "out").string(),
      dir_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("rules[0].of: 'bench1' names no landmark"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
  const app::testing::CliResult zero =
      app::testing::run_cli(VERGENCE_EXE, "run --scenario /dev/zero", dir_);
  EXPECT_EQ(zero.exit_code, 2) << zero.err;
  EXPECT_NE(zero.err.find("/dev/zero: the scenario file is a character device"), std::string::npos)
      << zero.err;
}
#endif

TEST(Scenario, NamesResolveUnderTheConfigDirectory) {
  EXPECT_EQ(resolve_scenario("corridor-round-trip", "/c"),
            std::filesystem::path{"/c/scenarios/corridor-round-trip.yaml"});
  EXPECT_EQ(resolve_scenario("my/own.yaml", "/c"), std::filesystem::path{"my/own.yaml"});
}

}  // namespace
}  // namespace vergence::scenario
