// Cooperative-grid scenario files (two-vehicles-campus): the shipped one loads with the paper's
// GPS degradation and points at a world that exists; bad files are refused naming the key.
#include "vergence/sim/campus.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

namespace vergence::sim {
namespace {

using app::resolve_scenario;
using app::scenario_kind;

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
  EXPECT_NE(error_of("kind: cooperative-grid\nname: t\n").find("world: missing"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "colour: red\n").find("colour: unknown key"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "duration_s: -1\n").find("duration_s: must be a number in"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "laser: {fov_deg: .nan}\n").find("laser.fov_deg"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "slam: {prob_hit: 0.3}\n").find("slam.prob_hit"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "overtaking: {vehicle: c, from_s: 1, to_s: 2, pedestrian: p}\n")
                .find("overtaking.vehicle: must name one of the vehicles"),
            std::string::npos);
  EXPECT_NE(error_of(kMinimal + "overtaking: {vehicle: a, from_s: 3, to_s: 2, pedestrian: p}\n")
                .find("overtaking.to_s"),
            std::string::npos);
  EXPECT_NE(error_of("kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles: []\n")
                .find("vehicles: must be a list of exactly two"),
            std::string::npos);
  EXPECT_NE(error_of("kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
                     "  - {name: A B, gps: {}, trajectory: []}\n  - {name: b}\n")
                .find("vehicles[0].name"),
            std::string::npos);
  EXPECT_NE(error_of("kind: cooperative-grid\nname: t\nworld: w.yaml\nvehicles:\n"
                     "  - {name: a, gps: {}, trajectory: [{t_s: 1, x_m: 0, z_m: 0}, "
                     "{t_s: 1, x_m: 0, z_m: 1}]}\n  - {name: b}\n")
                .find("vehicles[0].trajectory[1].t_s: must be later"),
            std::string::npos);
  EXPECT_NE(error_of("kind: active-slam\nname: t\n").find("kind: must be 'cooperative-grid'"),
            std::string::npos);
  EXPECT_NE(error_of("[1, 2").find("not valid YAML"), std::string::npos);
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
