// Scenario files: every file in config/scenarios loads and points at files that exist; bad
// files are refused with the key named.
#include <gtest/gtest.h>

#include <filesystem>

#include "vergence/app/run/campus.hpp"
#include "vergence/app/run/scenario.hpp"

namespace vergence::app {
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
  EXPECT_EQ(s.fixation, FixationPolicy::kSwitching);
  EXPECT_FALSE(s.set_head_limits);
}

TEST(Scenario, ErrorsNameTheKey) {
  EXPECT_NE(error_of("name: t\n").find("world: missing"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "fixation: sometimes\n").find("fixation"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "frame_rate_hz: .nan\n").find("frame_rate_hz"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "frame_rate_hz: 0\n").find("frame_rate_hz"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "colour: red\n").find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "head_limits: {max_velocity_rad_s: 1}\n").find("head_limits"),
            std::string::npos);
  EXPECT_NE(error_of("[1, 2").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "fixation: scripted\n").find("needs a script"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "script: [a, b]\n").find("script"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "known_landmarks: {a: 1}\n").find("known_landmarks"),
            std::string::npos);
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
  EXPECT_NE(error_of(kMinimal + "slip_scale: -1\n").find("slip_scale"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: {spin: 1}\n").find("unknown key 'spin'"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: {translation_fraction: 3}\n")
                .find("odometry_noise.translation_fraction"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "odometry_noise: 0.1\n").find("must be a map"), std::string::npos);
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

TEST(Scenario, NamesResolveUnderTheConfigDirectory) {
  EXPECT_EQ(resolve_scenario("corridor-round-trip", "/c"),
            std::filesystem::path{"/c/scenarios/corridor-round-trip.yaml"});
  EXPECT_EQ(resolve_scenario("my/own.yaml", "/c"), std::filesystem::path{"my/own.yaml"});
}

}  // namespace
}  // namespace vergence::app
