// Cooperative-grid scenario files (two-vehicles-campus): the shipped one loads with the paper's
// GPS degradation and points at a world that exists; bad files are refused naming the key.
#include "vergence/sim/campus.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

namespace vergence::sim {
namespace {

using scenario::resolve_scenario;
using scenario::scenario_kind;

const std::filesystem::path kConfig{VERGENCE_CONFIG_DIR};

const std::string kMinimal =
    "kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
    "  - {name: a, gps: {bias_x_m: 1}, trajectory: [{t_s: 0, x_m: 0, z_m: 0}, "
    "{t_s: 1, x_m: 0, z_m: 1}]}\n"
    "  - {name: b, gps: {}, trajectory: [{t_s: 0, x_m: 2, z_m: 0}, {t_s: 1, x_m: 2, z_m: 1}]}\n";

std::string error_of(const std::string& text) {
  try {
    parse_campus_scenario(text, "/x/s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(CampusScenario, TheShippedScenarioDegradesTheGpsAsThePaper) {
  const auto file = resolve_scenario("two-vehicles-campus", kConfig);
  EXPECT_EQ(scenario_kind(file), "cooperative-grid");
  EXPECT_EQ(scenario_kind(resolve_scenario("corridor-round-trip", kConfig)), "active-slam");
  const CampusScenario s = load_campus_scenario(file);
  EXPECT_EQ(s.name, "two-vehicles-campus");
  EXPECT_TRUE(std::filesystem::exists(s.world)) << s.world;
  ASSERT_EQ(s.vehicles.size(), 2U);
  const CampusVehicle* a = s.find_vehicle("a");
  const CampusVehicle* b = s.find_vehicle("b");
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_DOUBLE_EQ(a->gps_bias_x_m, 8.0);
  EXPECT_DOUBLE_EQ(a->gps_bias_z_m, 6.0);
  EXPECT_DOUBLE_EQ(a->gps_noise_sigma_m, 7.0);
  EXPECT_DOUBLE_EQ(b->gps_bias_x_m, -9.0);
  EXPECT_DOUBLE_EQ(b->gps_bias_z_m, 6.0);
  EXPECT_DOUBLE_EQ(b->gps_noise_sigma_m, 8.0);
  EXPECT_EQ(s.overtaking_vehicle, "a");
  EXPECT_FALSE(s.overtaking_pedestrian.empty());
  EXPECT_DOUBLE_EQ(s.datum.latitude_deg, 48.837);
  EXPECT_DOUBLE_EQ(s.datum.longitude_deg, 2.104);
  EXPECT_DOUBLE_EQ(s.datum.altitude_m, 120.0);
  // The street's detector and the robust merge (docs/grid.md).
  EXPECT_TRUE(s.merge_robust);
  EXPECT_GT(s.detection_static_after_s, 0.0);
}

TEST(CampusScenario, TheDdsConfigurationKeepsTrafficOnTheMachine) {
  // What vergence run sets CYCLONEDDS_URI to: the loopback interface, no multicast, and the one
  // unicast peer 127.0.0.1.
  std::ifstream in{kConfig / "dds" / "cyclonedds-loopback.xml"};
  ASSERT_TRUE(in);
  const std::string xml{std::istreambuf_iterator<char>(in), {}};
  EXPECT_NE(xml.find("<NetworkInterface address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer Address=\"127.0.0.1\"/>"), std::string::npos);
  std::size_t peers = 0;
  for (std::size_t at = xml.find("<Peer "); at != std::string::npos;
       at = xml.find("<Peer ", at + 1))
    ++peers;
  EXPECT_EQ(peers, 1U);
}

TEST(CampusScenario, DefaultsAndTheVehicleAsAMover) {
  const CampusScenario s = parse_campus_scenario(kMinimal, "/cfg/scenarios/t.yaml");
  EXPECT_EQ(s.world, std::filesystem::path{"/cfg/scenarios/w.yaml"});
  EXPECT_DOUBLE_EQ(s.exchange_period_s, 0.5);
  const world::Mover m = s.vehicles[1].as_mover();
  EXPECT_EQ(m.name, "vehicle_b");
  EXPECT_NEAR(m.pose_at(0.5)[1], 0.5, 1e-12);  // z halfway
  EXPECT_NEAR(m.size_m.z(), 4.5, 1e-12);       // a car's length by default
}

TEST(CampusScenario, ErrorsNameTheKey) {
  // Every problem as the common YAML reader words it: "FILE:LINE: expected ..., got ... (KEY)".
  struct Case {
    std::string text;
    const char* expected;
  };
  const std::string two_points = "trajectory: [{t_s: 0, x_m: 0, z_m: 0}, {t_s: 1, x_m: 0, z_m: 1}]";
  const Case cases[] = {
      {"kind: cooperative-grid\nname: t\n",
       "/x/s.yaml:1: expected a world file, got nothing (world)"},
      {kMinimal + "colour: red\n", "/x/s.yaml:7: unknown key; expected one of: kind, "},
      {kMinimal + "colour: red\n", "(colour)"},
      {kMinimal + "duration_s: -1\n",
       "/x/s.yaml:7: expected a number in [1, 3600], got '-1' (duration_s)"},
      {kMinimal + "laser: {fov_deg: .nan}\n",
       "expected a number in [1, 360], got '.nan' (laser.fov_deg)"},
      {kMinimal + "slam: {prob_hit: 0.3}\n",
       "expected a number in [0.51, 0.99], got '0.3' (slam.prob_hit)"},
      {kMinimal + "map_every: 2.5\n", "expected an integer in [1, 1000], got '2.5' (map_every)"},
      {kMinimal + "merge_objective: best\n",
       "/x/s.yaml:7: expected paper or robust, got 'best' (merge_objective)"},
      {kMinimal + "detection: {static_after_s: -1}\n",
       "expected a number in [0, 60], got '-1' (detection.static_after_s)"},
      {kMinimal + "datum: {latitude_deg: 95, longitude_deg: 2}\n",
       "expected a number in [-90, 90], got '95' (datum.latitude_deg)"},
      {kMinimal + "datum: {latitude_deg: 48.8}\n",
       "expected a number in [-180, 180], got nothing (datum.longitude_deg)"},
      {kMinimal + "datum: {latitude_deg: 48.8, longitude_deg: 2, altitude_m: 120000}\n",
       "got '120000' (datum.altitude_m)"},
      {kMinimal + "exchange_period_s: 0.05\nscan_period_s: 0.1\n",
       "expected at least scan_period_s (0.1), got '0.05' (exchange_period_s)"},
      {kMinimal + "overtaking: {vehicle: c, from_s: 1, to_s: 2, pedestrian: p}\n",
       "/x/s.yaml:7: expected the name of one of the vehicles, a or b, got 'c' "
       "(overtaking.vehicle)"},
      {kMinimal + "overtaking: {vehicle: a, from_s: 3, to_s: 2, pedestrian: p}\n",
       "expected a time later than from_s (3 s), got '2' (overtaking.to_s)"},
      {kMinimal + "overtaking: {vehicle: a, from_s: 1, to_s: 2}\n",
       "expected a mover of the world, got nothing (overtaking.pedestrian)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles: []\n",
       "/x/s.yaml:4: expected a list of exactly two vehicles, got a list of 0 (vehicles)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: A B, gps: {}, trajectory: []}\n  - {name: b}\n",
       "/x/s.yaml:5: expected 1 to 32 characters of a-z, 0-9 and _ (it names DDS topics), got "
       "'A B' (vehicles[0].name)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: a, gps: {}, trajectory: [{t_s: 1, x_m: 0, z_m: 0}, "
       "{t_s: 1, x_m: 0, z_m: 1}]}\n  - {name: b}\n",
       "expected a time later than the previous point's (1 s), got '1' "
       "(vehicles[0].trajectory[1].t_s)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: a, " +
           two_points + "}\n  - {name: b}\n",
       "/x/s.yaml:5: expected a map {bias_x_m, bias_z_m, noise_sigma_m}, got nothing "
       "(vehicles[0].gps)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: a, size: [1, 2], gps: {}, " +
           two_points + "}\n  - {name: b}\n",
       "expected [width, height, length] in metres, got a list of 2 (vehicles[0].size)"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: a, size: [1, 0, 2], gps: {}, " +
           two_points + "}\n  - {name: b}\n",
       "expected a number in (0, 20], got '0' (vehicles[0].size[1])"},
      {"kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
       "  - {name: a, gps: {}, " +
           two_points + "}\n  - {name: a, gps: {}, " + two_points + "}\n",
       "/x/s.yaml:6: expected a name other than vehicles[0]'s, got 'a' (vehicles[1].name)"},
      {"kind: active-slam\nname: t\n",
       "/x/s.yaml:1: expected cooperative-grid for this kind of scenario, got 'active-slam' "
       "(kind)"},
      {"- a list\n", "/x/s.yaml:1: expected a scenario (a YAML map), got a list"},
      {"", "/x/s.yaml: the file is empty; expected a scenario"},
      {"[1, 2", "/x/s.yaml:1: not valid YAML"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.text << "\n gave: " << e;
  }
}

// --set on a cooperative-grid scenario: a key of the file or of one of its maps, checked as the
// file is, and said as the user's setting when it is wrong.
TEST(CampusScenario, SettingsReplaceTheFilesValuesAndAreCheckedAsTheFileIs) {
  const auto set = [](std::initializer_list<const char*> texts) {
    std::vector<scenario::Setting> out;
    for (const char* t : texts)
      out.push_back(scenario::parse_setting(t));
    return out;
  };
  const CampusScenario s = parse_campus_scenario(
      kMinimal + "slam: {prob_hit: 0.8}\n", "/x/s.yaml",
      set({"merge_unknown_value=0.3", "slam.prob_miss=0.4", "datum.latitude_deg=10",
           "datum.longitude_deg=20", "grid.resolution_m=0.5"}));
  EXPECT_DOUBLE_EQ(s.merge_unknown_value, 0.3);
  EXPECT_DOUBLE_EQ(s.slam_prob_hit, 0.8) << "the file's value beside a set one stays";
  EXPECT_DOUBLE_EQ(s.slam_prob_miss, 0.4);
  EXPECT_DOUBLE_EQ(s.datum.latitude_deg, 10.0);
  EXPECT_DOUBLE_EQ(s.grid_resolution_m, 0.5);
  EXPECT_FALSE(s.merge_robust) << "the paper's objective by default";
  EXPECT_TRUE(
      parse_campus_scenario(kMinimal, "/x/s.yaml", set({"merge_objective=robust"})).merge_robust);
  ASSERT_EQ(s.settings.size(), 5U);
  EXPECT_EQ(s.settings[0].text(), "merge_unknown_value=0.3");
  const auto error = [](const std::vector<scenario::Setting>& settings) {
    try {
      parse_campus_scenario(kMinimal, "/x/s.yaml", settings);
    } catch (const ScenarioError& e) {
      return std::string{e.what()};
    }
    return std::string{};
  };
  EXPECT_EQ(error(set({"slam.prob_hit=0.3"})),
            "--set slam.prob_hit=0.3: expected a number in [0.51, 0.99], got '0.3'");
  EXPECT_NE(error(set({"slam.prob_hits=0.8"}))
                .find("--set slam.prob_hits=0.8: unknown key slam.prob_hits (nearest: "
                      "slam.prob_hit"),
            std::string::npos)
      << error(set({"slam.prob_hits=0.8"}));
  EXPECT_NE(error(set({"kind=active-slam"})).find("unknown key kind"), std::string::npos);
  EXPECT_NE(error(set({"map_every=[1"})).find("--set map_every=[1"), std::string::npos)
      << error(set({"map_every=[1"}));
  EXPECT_NE(error(set({"map_every=[1"})).find("not valid YAML"), std::string::npos);
  const auto keys = campus_setting_keys();
  EXPECT_NE(std::find(keys.begin(), keys.end(), "detection.static_margin_cells"), keys.end());
}

TEST(CampusScenario, AMissingFileIsAnErrorNamingIt) {
  try {
    (void)scenario_kind("/nonexistent/s.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/s.yaml: the scenario file does not exist"),
              std::string::npos)
        << e.what();
  }
}

TEST(CampusScenario, ThePedestrianOfTheOvertakingNamesAMoverOfTheWorld) {
  // A typo left the overtaking metrics without their pedestrian, silently.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("vergence-campus-xref-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string vehicles =
      "vehicles:\n"
      "  - {name: a, gps: {}, trajectory: [{t_s: 0, x_m: 0, z_m: 0}, {t_s: 1, x_m: 0, z_m: 1}]}\n"
      "  - {name: b, gps: {}, trajectory: [{t_s: 0, x_m: 2, z_m: 0}, {t_s: 1, x_m: 2, z_m: 1}]}\n";
  const std::string head =
      "kind: cooperative-grid\nname: t\nworld: " + (kConfig / "worlds" / "campus.yaml").string() +
      "\n";
  std::ofstream{dir / "typo.yaml"}
      << head
      << "overtaking:\n  vehicle: a\n  from_s: 1\n  to_s: 2\n  pedestrian: pedestrian_hiden\n"
      << vehicles;
  try {
    (void)check_campus_references(load_campus_scenario(dir / "typo.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((dir / "typo.yaml").string() +
                     ":8: overtaking.pedestrian: 'pedestrian_hiden' names no mover"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("nearest: pedestrian_hidden"), std::string::npos) << m;
  }
  std::ofstream{dir / "ok.yaml"} << head
                                 << "overtaking: {vehicle: a, from_s: 1, to_s: 2, "
                                    "pedestrian: pedestrian_hidden}\n"
                                 << vehicles;
  EXPECT_NO_THROW((void)check_campus_references(load_campus_scenario(dir / "ok.yaml")));
  std::ofstream{dir / "noworld.yaml"} << "kind: cooperative-grid\nname: t\nworld: nowhere.yaml\n"
                                      << vehicles;
  try {
    (void)check_campus_references(load_campus_scenario(dir / "noworld.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(":3: world: '" + (dir / "nowhere.yaml").string()),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vergence::sim
