// Plan files: a full plan and the defaults parse, every shipped plan loads, and each kind of bad
// input gives a NavError naming the source, the key and what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vergence/nav/plan.hpp"

namespace vergence::nav {
namespace {

using ::testing::HasSubstr;

TEST(PlanParse, FullPlan) {
  const Plan plan = parse_plan(R"(
name: corridor-round-trip
mode: steps
step_m: 0.5
speed_mps: 0.25
arrive_tolerance_m: 0.1
laps: 3
waypoints: [[0.0, 6.0], [0.5, 0.0]]
rules:
  - {keep: left, of: bench_1, clearance_m: 0.7}
  - {keep: right, of: bench_2}
)",
                               "test.yaml");
  EXPECT_EQ(plan.name, "corridor-round-trip");
  EXPECT_EQ(plan.mode, MotionMode::steps);
  EXPECT_DOUBLE_EQ(plan.step_m, 0.5);
  EXPECT_DOUBLE_EQ(plan.speed_mps, 0.25);
  EXPECT_DOUBLE_EQ(plan.arrive_tolerance_m, 0.1);
  EXPECT_EQ(plan.laps, 3);
  ASSERT_EQ(plan.waypoints.size(), 2U);
  EXPECT_DOUBLE_EQ(plan.waypoints[0].z_m, 6.0);
  EXPECT_DOUBLE_EQ(plan.waypoints[1].x_m, 0.5);
  ASSERT_EQ(plan.rules.size(), 2U);
  EXPECT_EQ(plan.rules[0].landmark, "bench_1");
  EXPECT_EQ(plan.rules[0].side, Side::left);
  EXPECT_DOUBLE_EQ(plan.rules[0].clearance_m, 0.7);
  EXPECT_EQ(plan.rules[1].side, Side::right);
  EXPECT_DOUBLE_EQ(plan.rules[1].clearance_m, 0.6);
}

TEST(PlanParse, DefaultsAndNameFromSource) {
  const Plan plan = parse_plan("waypoints: [[1, 2]]\n", "config/plans/short-hop.yaml");
  EXPECT_EQ(plan.name, "short-hop");
  EXPECT_EQ(plan.mode, MotionMode::continuous);
  EXPECT_DOUBLE_EQ(plan.speed_mps, 0.3);
  EXPECT_DOUBLE_EQ(plan.arrive_tolerance_m, 0.15);
  EXPECT_EQ(plan.laps, 1);
  EXPECT_TRUE(plan.rules.empty());
}

TEST(PlanParse, ShippedPlansLoad) {
  const std::filesystem::path dir = std::filesystem::path(VERGENCE_SOURCE_DIR) / "config/plans";
  for (const char* name : {"corridor-round-trip", "ground-truth-corridor", "known-landmarks",
                           "obstacle-course", "fixation-switching"}) {
    SCOPED_TRACE(name);
    const Plan plan = load_plan(dir / (std::string(name) + ".yaml"));
    EXPECT_EQ(plan.name, name);
    EXPECT_FALSE(plan.waypoints.empty());
  }
  const Plan round_trip = load_plan(dir / "corridor-round-trip.yaml");
  EXPECT_EQ(round_trip.laps, 2);
  const Plan course = load_plan(dir / "obstacle-course.yaml");
  ASSERT_EQ(course.rules.size(), 2U);
  EXPECT_EQ(course.rules[0].side, Side::right);
  EXPECT_EQ(course.rules[1].side, Side::left);
}

// Parses `text` expecting a NavError whose message contains every one of `parts` and whose key is
// `key`.
void expect_error(const std::string& text, const std::string& key,
                  std::initializer_list<std::string> parts) {
  SCOPED_TRACE(text);
  try {
    static_cast<void>(parse_plan(text, "bad.yaml"));
    FAIL() << "no NavError";
  } catch (const NavError& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, ::testing::StartsWith("bad.yaml"));
    EXPECT_EQ(e.source(), "bad.yaml");
    EXPECT_EQ(e.key(), key) << message;
    for (const std::string& part : parts)
      EXPECT_THAT(message, HasSubstr(part));
  }
}

TEST(PlanErrors, UnknownKey) {
  expect_error("waypoints: [[0, 1]]\nspead_mps: 0.3\n", "spead_mps",
               {"bad.yaml:2:", "unknown key", "speed_mps", "(spead_mps)"});
  expect_error("waypoints: [[0, 1]]\nrules: [{keep: left, of: a, side: 1}]\n", "rules[0].side",
               {"unknown key", "clearance_m"});
}

TEST(PlanErrors, WrongTypes) {
  expect_error("waypoints: [[0, 1]]\nspeed_mps: fast\n", "speed_mps",
               {"expected a finite number > 0", "'fast'"});
  expect_error("waypoints: [[0, 1]]\nspeed_mps: [1]\n", "speed_mps", {"a list"});
  expect_error("waypoints: {a: 1}\n", "waypoints", {"non-empty list", "a map"});
  expect_error("waypoints: [[0, 1, 2]]\n", "waypoints[0]", {"[x_m, z_m]"});
  expect_error("waypoints: [[0, 1], [x, 1]]\n", "waypoints[1][0]", {"'x'"});
  expect_error("waypoints: [[0, 1]]\nname: [a]\n", "name", {"non-empty string"});
  expect_error("waypoints: [[0, 1]]\nrules: {keep: left}\n", "rules", {"list of rules"});
  expect_error("waypoints: [[0, 1]]\nrules: [left]\n", "rules[0]", {"{keep, of, clearance_m}"});
  expect_error("- 1\n- 2\n", "", {"expected a plan (a map)"});
}

TEST(PlanErrors, BadNumbers) {
  expect_error("waypoints: [[0, 1]]\nspeed_mps: .nan\n", "speed_mps", {"finite", "'.nan'"});
  expect_error("waypoints: [[0, 1]]\nspeed_mps: -0.3\n", "speed_mps", {"> 0", "'-0.3'"});
  expect_error("waypoints: [[0, 1]]\nspeed_mps: 0\n", "speed_mps", {"> 0"});
  expect_error("waypoints: [[0, 1]]\narrive_tolerance_m: -1\n", "arrive_tolerance_m", {"> 0"});
  expect_error("waypoints: [[0, 1]]\nstep_m: .inf\n", "step_m", {"finite"});
  expect_error("waypoints: [[0, .inf]]\n", "waypoints[0][1]", {"finite"});
  expect_error("waypoints: [[0, 1]]\nrules: [{keep: left, of: a, clearance_m: -0.1}]\n",
               "rules[0].clearance_m", {">= 0"});
}

TEST(PlanErrors, Waypoints) {
  expect_error("name: x\n", "waypoints", {"missing"});
  expect_error("waypoints: []\n", "waypoints", {"non-empty list"});
}

TEST(PlanErrors, EnumsAndLaps) {
  expect_error("waypoints: [[0, 1]]\nrules: [{keep: above, of: a}]\n", "rules[0].keep",
               {"expected left or right", "'above'"});
  expect_error("waypoints: [[0, 1]]\nrules: [{of: a}]\n", "rules[0].keep", {"missing"});
  expect_error("waypoints: [[0, 1]]\nrules: [{keep: left}]\n", "rules[0].of", {"missing"});
  expect_error("waypoints: [[0, 1]]\nmode: walking\n", "mode", {"continuous or steps"});
  expect_error("waypoints: [[0, 1]]\nlaps: 0\n", "laps", {"integer in [1,", "'0'"});
  expect_error("waypoints: [[0, 1]]\nlaps: 1.5\n", "laps", {"integer"});
}

TEST(PlanErrors, SyntaxAndEmpty) {
  expect_error("waypoints: [[0, 1]\n", "", {"not valid YAML"});
  expect_error("", "", {"empty"});
  expect_error(std::string(100, '['), "", {"levels of nesting"});
}

TEST(PlanErrors, MissingFileIsNamed) {
  try {
    static_cast<void>(load_plan("/nonexistent/plans/nowhere.yaml"));
    FAIL() << "no NavError";
  } catch (const NavError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("/nonexistent/plans/nowhere.yaml"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("cannot open"));
  }
}

TEST(PlanParse, RulesRememberTheLineOfTheirLabel) {
  // The line is what a cross-reference error (app::check_references) points the user at.
  const Plan plan = parse_plan(
      "waypoints: [[0, 1]]\nrules:\n  - {keep: left, of: bench_1}\n  - keep: right\n"
      "    of: bench_2\n",
      "p.yaml");
  ASSERT_EQ(plan.rules.size(), 2U);
  EXPECT_EQ(plan.rules[0].line, 3);
  EXPECT_EQ(plan.rules[1].line, 5);
}

TEST(PlanErrors, OnlyRegularFilesOfBoundedSizeAreRead) {
  // /dev/zero would be read until memory runs out, a FIFO would block the reader forever.
  const auto error_of = [](const std::filesystem::path& p) {
    try {
      static_cast<void>(load_plan(p));
    } catch (const NavError& e) {
      return std::string(e.what());
    }
    return std::string("no NavError");
  };
  EXPECT_THAT(error_of("/dev/zero"), HasSubstr("/dev/zero"));
  EXPECT_THAT(error_of("/dev/zero"), HasSubstr("is a character device, not a regular file"));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("vergence-plan-files-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path fifo = dir / "plan.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(error_of(fifo), HasSubstr("is a FIFO, not a regular file"));
  EXPECT_THAT(error_of(dir), HasSubstr("is a folder, not a regular file"));
  const std::filesystem::path big = dir / "big.yaml";
  std::ofstream(big) << "waypoints: [[0, 1]]\n" << std::string(2U << 20U, '#') << "\n";
  EXPECT_THAT(error_of(big), HasSubstr("at most 1 MiB"));
  std::filesystem::remove_all(dir);
}

TEST(PlanErrors, ValidateCatchesPlansBuiltInCode) {
  Plan plan;
  EXPECT_THROW(validate_plan(plan, "code"), NavError);
  plan.waypoints.push_back({0.0, 1.0});
  EXPECT_NO_THROW(validate_plan(plan, "code"));
  plan.laps = 0;
  EXPECT_THROW(validate_plan(plan, "code"), NavError);
}

}  // namespace
}  // namespace vergence::nav
