// The firmware's odometry (from the drive and steering encoders) against the plant's true pose.
//   * Without slip noise and without backlash in the base, it stays within the bound set by the
//     encoders' quantisation: 1 count of steering (3.1e-5 rad) turns the heading by at most
//     D·δs/(L·cos²s) ≈ 3.5e-4 rad over the 5 m below, which moves the position by ≈ D·δφ/2 ≈ 1 mm;
//     we allow 1 mrad and 3 mm.
//   * With the default robot's slip noise, the distance error after D metres has the variance
//     σ_d²·D and the heading error σ_φ²·D (the plant's model): checked over 16 seeds against the
//     χ² bounds of a 99.9 % interval.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

using fw::AxisId;

double wrap(double a) {
  return std::remainder(a, 2.0 * std::acos(-1.0));
}

TEST(Odometry, WithoutSlipStaysWithinTheQuantisationBound) {
  plant::RobotParams robot = robot_at_zero();
  robot.vehicle.slip = {};
  for (auto& a : robot.axes) {
    if (a.name == "steering" || a.name == "drive") a.gearbox.backlash_rad = 0.0;
  }
  HilRig rig(robot);
  rig.enable_all();
  ASSERT_EQ(rig.ctl().set_velocity(AxisId::drive, 10.0), fw::CommandResult::ok);  // 1 m/s
  rig.run(1.0);
  ASSERT_EQ(rig.ctl().move_to(AxisId::steering, 0.2), fw::CommandResult::ok);
  rig.run(4.5);
  const auto& truth = rig.plant().vehicle();
  const fw::OdometryPose pose = rig.ctl().status().pose;
  ASSERT_GT(truth.distance_m(), 4.0);
  EXPECT_GT(std::abs(truth.pose().heading_rad), 1.0);  // it really turned
  EXPECT_NEAR(pose.x_m, truth.pose().x_m, 0.003);
  EXPECT_NEAR(pose.z_m, truth.pose().z_m, 0.003);
  EXPECT_NEAR(wrap(pose.heading_rad - truth.pose().heading_rad), 0.0, 0.001);
  EXPECT_NEAR(pose.distance_m, truth.distance_m(), 0.001);
}

TEST(Odometry, WithSlipNoiseDriftsAsTheSlipModelPredicts) {
  const int runs = 16;
  const double speed_rad_s = 10.0, drive_s = 3.0;
  std::vector<double> distance_err, heading_err;
  double distance_m = 0.0;
  plant::VehicleSlipParams slip;
  for (int r = 0; r < runs; ++r) {
    plant::RobotParams robot = robot_at_zero();
    slip = robot.vehicle.slip;
    robot.simulation.seed = 1000 + static_cast<std::uint64_t>(r);
    HilRig rig(robot);
    rig.enable_all();
    ASSERT_EQ(rig.ctl().set_velocity(AxisId::drive, speed_rad_s), fw::CommandResult::ok);
    rig.run(drive_s);
    ASSERT_EQ(rig.ctl().set_velocity(AxisId::drive, 0.0), fw::CommandResult::ok);
    rig.run(0.8);
    const auto& truth = rig.plant().vehicle();
    const fw::OdometryPose pose = rig.ctl().status().pose;
    distance_m = truth.rolled_m();
    distance_err.push_back(truth.distance_m() - pose.distance_m);
    heading_err.push_back(wrap(truth.pose().heading_rad - pose.heading_rad));
  }
  ASSERT_GT(slip.longitudinal_sigma_sqrt_m, 0.0);
  ASSERT_GT(distance_m, 2.0);
  auto variance_ratio = [&](const std::vector<double>& e, double sigma) {
    double sum2 = 0.0;
    for (double v : e)
      sum2 += v * v;  // the model's mean error is zero
    return sum2 / static_cast<double>(e.size()) / (sigma * sigma * distance_m);
  };
  // χ²(16)/16 has its 0.05 % and 99.95 % quantiles at 0.25 and 2.46.
  const double d = variance_ratio(distance_err, slip.longitudinal_sigma_sqrt_m);
  const double h = variance_ratio(heading_err, slip.heading_sigma_rad_per_sqrt_m);
  RecordProperty("distance_variance_ratio", std::to_string(d));
  RecordProperty("heading_variance_ratio", std::to_string(h));
  EXPECT_GT(d, 0.25);
  EXPECT_LT(d, 2.46);
  EXPECT_GT(h, 0.25);
  EXPECT_LT(h, 2.46);
}

}  // namespace
}  // namespace vergence::emulator::test
