#include "vergence/plant/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace vergence::plant {
namespace {

const std::filesystem::path kDefault = default_robot_config_path(VERGENCE_SOURCE_DIR);

std::string read_default() {
  std::ifstream in(kDefault);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Parses `text` and returns the error (fails the test if there was none).
ConfigError error_of(const std::string& text) {
  try {
    parse_robot_config(text, "robot.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << text;
  return ConfigError("", 0, "", "");
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RobotConfig, DefaultRobotLoadsWithSixAxesAndAVehicle) {
  const RobotParams robot = load_robot_config(kDefault);
  ASSERT_EQ(robot.axes.size(), 6U);
  EXPECT_EQ(robot.axes[0].name, "pan");
  EXPECT_EQ(robot.axes[1].name, "elevation");
  EXPECT_EQ(robot.axes[2].name, "vergence_left");
  EXPECT_EQ(robot.axes[3].name, "vergence_right");
  EXPECT_EQ(robot.axes[4].name, "steering");
  EXPECT_EQ(robot.axes[5].name, "drive");
  EXPECT_EQ(robot.simulation.servo_rate_hz, 10000.0);
  EXPECT_DOUBLE_EQ(robot.head.interocular_m, 0.338);
  EXPECT_DOUBLE_EQ(robot.axes[0].motor.resistance_ohm, 1.0);
  EXPECT_DOUBLE_EQ(robot.axes[0].gearbox.ratio, 30.0);
  EXPECT_TRUE(robot.axes[0].hard_stop.enabled);
  ASSERT_EQ(robot.axes[0].limit_switches.size(), 2U);
  EXPECT_EQ(robot.axes[0].limit_switches[0].side, LimitSide::below);
  EXPECT_FALSE(robot.axes[5].hard_stop.enabled);
  EXPECT_TRUE(robot.vehicle.enabled);
  EXPECT_EQ(robot.vehicle.kinematics, VehicleKinematics::bicycle);
  EXPECT_DOUBLE_EQ(robot.vehicle.slip.longitudinal_sigma_sqrt_m, 0.01);
}

TEST(RobotConfig, MissingRequiredKeyNamesFileKeyAndExpectation) {
  const auto e = error_of(replaced(read_default(), "      resistance_ohm: 1.0\n", ""));
  EXPECT_EQ(e.file(), "robot.yaml");
  EXPECT_EQ(e.key(), "axes.pan.motor.resistance_ohm");
  EXPECT_NE(e.expected().find("missing"), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("robot.yaml:"), std::string::npos);
}

TEST(RobotConfig, WrongTypeAndRangeAreReportedWithTheLine) {
  auto e = error_of(replaced(read_default(), "ratio: 30.0", "ratio: fast"));
  EXPECT_EQ(e.key(), "axes.pan.gearbox.ratio");
  EXPECT_NE(e.expected().find("a number > 0"), std::string::npos);
  EXPECT_NE(e.expected().find("'fast'"), std::string::npos);
  EXPECT_GT(e.line(), 40);
  e = error_of(replaced(read_default(), "efficiency: 0.85", "efficiency: 1.5"));
  EXPECT_EQ(e.key(), "axes.pan.gearbox.efficiency");
  e = error_of(replaced(read_default(), "counts_per_rev: 2000", "counts_per_rev: 20.5"));
  EXPECT_EQ(e.key(), "axes.pan.encoder.counts_per_rev");
  e = error_of(replaced(read_default(), "resistance_ohm: 1.0", "resistance_ohm: .nan"));
  EXPECT_EQ(e.key(), "axes.pan.motor.resistance_ohm");
}

TEST(RobotConfig, UnknownKeyIsATypo) {
  const auto e = error_of(replaced(read_default(), "resistance_ohm: 1.0", "resistence_ohm: 1.0"));
  EXPECT_EQ(e.key(), "axes.pan.motor.resistence_ohm");
  EXPECT_NE(e.expected().find("unknown key"), std::string::npos);
  EXPECT_NE(e.expected().find("resistance_ohm"), std::string::npos);
}

TEST(RobotConfig, EnumsAndCrossChecks) {
  auto e = error_of(replaced(read_default(), "mount: motor", "mount: shaft"));
  EXPECT_EQ(e.key(), "axes.pan.encoder.mount");
  EXPECT_NE(e.expected().find("'motor' or 'output'"), std::string::npos);
  e = error_of(replaced(read_default(), "steering_axis: steering", "steering_axis: rudder"));
  EXPECT_EQ(e.key(), "vehicle.steering_axis");
  e = error_of(replaced(read_default(), "initial_position_rad: 0.30", "initial_position_rad: 3.5"));
  EXPECT_EQ(e.key(), "axes.pan.initial_position_rad");
  e = error_of(replaced(read_default(), "servo_rate_hz: 10000", "servo_rate_hz: 3000"));
  EXPECT_EQ(e.key(), "simulation.servo_rate_hz");
}

TEST(RobotConfig, BrokenYamlEmptyAndUnreadableFiles) {
  auto e = error_of("axes: {pan: [1, 2");
  EXPECT_NE(e.expected().find("not valid YAML"), std::string::npos);
  e = error_of("");
  EXPECT_NE(e.expected().find("empty"), std::string::npos);
  e = error_of("axes: 3");
  EXPECT_EQ(e.key(), "axes");
  e = error_of("- 1\n- 2\n");
  EXPECT_NE(e.expected().find("expected a map"), std::string::npos);
  try {
    load_robot_config("/nonexistent/robot.yaml");
    ADD_FAILURE();
  } catch (const ConfigError& err) {
    EXPECT_EQ(err.file(), "/nonexistent/robot.yaml");
    EXPECT_NE(err.expected().find("cannot open"), std::string::npos);
  }
}

TEST(RobotConfig, MinimalAxisUsesDocumentedDefaults) {
  const RobotParams robot = parse_robot_config(R"(
axes:
  solo:
    motor: {resistance_ohm: 3, torque_constant_nm_per_a: 0.01, back_emf_v_s_per_rad: 0.01,
            rotor_inertia_kg_m2: 1e-6}
    gearbox: {ratio: 5}
    load: {inertia_kg_m2: 1e-5}
    encoder: {counts_per_rev: 512}
)",
                                               "mini.yaml");
  ASSERT_EQ(robot.axes.size(), 1U);
  const AxisParams& a = robot.axes[0];
  EXPECT_EQ(a.motor.inductance_h, 0.0);
  EXPECT_EQ(a.gearbox.efficiency, 1.0);
  EXPECT_EQ(a.bridge.supply_v, 24.0);
  EXPECT_EQ(a.load.static_nm, 0.0);
  EXPECT_FALSE(a.hard_stop.enabled);
  EXPECT_FALSE(robot.vehicle.enabled);
  EXPECT_EQ(robot.simulation.substeps, 4U);
}

}  // namespace
}  // namespace vergence::plant
