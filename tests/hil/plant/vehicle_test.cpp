#include "vergence/plant/vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace vergence::plant {
namespace {

VehicleParams ideal() {
  VehicleParams p;
  p.wheelbase_m = 0.5;
  p.wheel_radius_m = 0.1;
  return p;
}

TEST(Vehicle, StraightLineAlongTheHeading) {
  VehicleParams p = ideal();
  p.initial_pose.heading_rad = std::numbers::pi / 2.0;  // facing +x (left)
  Vehicle v(p, 1);
  for (int k = 0; k < 100; ++k)
    v.advance(0.0, 0.1);  // 100 × 1 cm
  EXPECT_NEAR(v.pose().x_m, 1.0, 1e-12);
  EXPECT_NEAR(v.pose().z_m, 0.0, 1e-12);
  EXPECT_NEAR(v.distance_m(), 1.0, 1e-12);
}

TEST(Vehicle, BicycleDrivesACircleOfRadiusLOverTanS) {
  const VehicleParams p = ideal();
  Vehicle v(p, 1);
  const double s = 0.3;
  const double radius = p.wheelbase_m / std::tan(s);
  const int n = 1000;
  const double step_m = 2.0 * std::numbers::pi * radius / n;
  for (int k = 0; k < n / 4; ++k)
    v.advance(s, step_m / p.wheel_radius_m);
  // A quarter turn to the left from facing +z: at (x, z) = (R, R), facing +x.
  EXPECT_NEAR(v.pose().x_m, radius, 1e-9);
  EXPECT_NEAR(v.pose().z_m, radius, 1e-9);
  EXPECT_NEAR(v.pose().heading_rad, std::numbers::pi / 2.0, 1e-9);
  for (int k = n / 4; k < n; ++k)
    v.advance(s, step_m / p.wheel_radius_m);
  EXPECT_NEAR(v.pose().x_m, 0.0, 1e-9);
  EXPECT_NEAR(v.pose().z_m, 0.0, 1e-9);
  EXPECT_NEAR(v.pose().heading_rad, 0.0, 1e-9);
}

TEST(Vehicle, ArcIntegrationIsExactInOneStep) {
  // One step around a half circle equals many small ones.
  const VehiclePose start{};
  const double radius = 2.0;
  const VehiclePose end = integrate_arc(start, std::numbers::pi * radius, std::numbers::pi);
  EXPECT_NEAR(end.x_m, 2.0 * radius, 1e-12);
  EXPECT_NEAR(end.z_m, 0.0, 1e-12);
  EXPECT_NEAR(std::abs(end.heading_rad), std::numbers::pi, 1e-12);
}

TEST(Vehicle, TricycleAxleMovesRimTimesCosineOfSteering) {
  VehicleParams p = ideal();
  p.kinematics = VehicleKinematics::tricycle;
  Vehicle v(p, 1);
  const double s = 0.4;
  v.advance(s, 1.0);  // the front rim rolls 0.1 m
  EXPECT_NEAR(v.distance_m(), 0.1 * std::cos(s), 1e-15);
  EXPECT_NEAR(v.pose().heading_rad, 0.1 * std::sin(s) / p.wheelbase_m, 1e-15);
  EXPECT_NEAR(v.rolled_m(), 0.1, 1e-15);
}

TEST(Vehicle, SlipBiasScalesTheDistance) {
  VehicleParams p = ideal();
  p.slip.longitudinal_bias = -0.02;  // the wheel spins 2 % more than the ground moves
  Vehicle v(p, 1);
  for (int k = 0; k < 100; ++k)
    v.advance(0.0, 0.1);
  EXPECT_NEAR(v.pose().z_m, 0.98, 1e-12);
  EXPECT_NEAR(v.rolled_m(), 1.0, 1e-12);
}

// The distance and heading errors are random walks in distance: variance σ²·D for each.
TEST(Vehicle, SlipNoiseVarianceGrowsLinearlyWithDistance) {
  VehicleParams p = ideal();
  p.slip.longitudinal_sigma_sqrt_m = 0.01;
  p.slip.heading_sigma_rad_per_sqrt_m = 0.005;
  const int runs = 2000;
  const double distance_m = 2.0;
  const int steps = 200;
  double sum_d = 0.0, sum_d2 = 0.0, sum_h2 = 0.0;
  for (int r = 0; r < runs; ++r) {
    Vehicle v(p, Rng::derive_seed(99, static_cast<std::uint64_t>(r)));
    for (int k = 0; k < steps; ++k)
      v.advance(0.0, distance_m / steps / p.wheel_radius_m);
    const double err = v.distance_m() - distance_m;
    sum_d += err;
    sum_d2 += err * err;
    sum_h2 += v.pose().heading_rad * v.pose().heading_rad;
  }
  const double var_d = sum_d2 / runs - (sum_d / runs) * (sum_d / runs);
  const double var_h = sum_h2 / runs;
  const double tol = 5.0 * std::sqrt(2.0 / runs);  // 5 standard errors of a sample variance
  EXPECT_NEAR(var_d / (0.01 * 0.01 * distance_m), 1.0, tol);
  EXPECT_NEAR(var_h / (0.005 * 0.005 * distance_m), 1.0, tol);
}

}  // namespace
}  // namespace vergence::plant
