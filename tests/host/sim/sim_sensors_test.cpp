// The simulated laser and GPS behind the host's ScanSource / GpsSource interfaces (issue #8):
// samples at the vehicle's true pose on their clock, in the frames the grid library expects.
#include "vergence/sim/sim_sensors.hpp"
#include "vergence/coop/vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vergence::sim {
namespace {

// A wall across the road at z = 20 (x from -10 to 10), 3 m high.
world::Scene wall_scene() {
  return world::parse_scene(
      "textures:\n  w: {type: uniform}\n"
      "planes:\n  - {texture: w, origin: [10, 0, 20], u: [-20, 0, 0], v: [0, 3, 0]}\n",
      "wall.yaml");
}

// Driving along +z at 2 m/s from the origin.
world::GroundPose driving(double t) {
  return {0.0, 2.0 * t, 0.0};
}

TEST(SimScanSource, ScansOnItsClockFromTheTruePoseUntilTheEnd) {
  const world::Scene scene = wall_scene();
  world::LaserOptions lo;
  lo.angle_min_rad = -0.5;
  lo.angle_max_rad = 0.5;
  lo.resolution_rad = 0.01;
  lo.range_sigma_m = 0.0;
  lo.mount_forward_m = 1.0;
  SimScanSource scans{scene, lo, driving, {0.5, 0.25, 1.5}};
  EXPECT_NE(scans.describe().find("laser"), std::string::npos);
  std::vector<double> times;
  while (const auto s = scans.next()) {
    times.push_back(s->time_s);
    // The middle beam looks straight ahead from 1 m in front of the vehicle at z = 2 t.
    const std::size_t mid = s->ranges_m.size() / 2;
    EXPECT_NEAR(s->ranges_m[mid], 20.0 - 2.0 * s->time_s - 1.0, 1e-4);
    EXPECT_NEAR(s->angle_min_rad + static_cast<double>(mid) * s->angle_increment_rad, 0.0, 1e-9);
  }
  EXPECT_EQ(times, (std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5}));
  EXPECT_FALSE(scans.next());
}

TEST(SimScanSource, EndPointsLandOnTheWallInTheGridFrame) {
  // Heading 0.3 rad (from +z towards +x, i.e. turned left): the grid frame has X = z, Y = x,
  // θ counter-clockwise, so every end point of the converted scan, placed with the converted
  // pose, lies on the wall X = 20.
  const world::Scene scene = wall_scene();
  world::LaserOptions lo;
  lo.range_sigma_m = 0.0;
  lo.mount_forward_m = 0.5;
  const world::GroundPose pose{1.0, 3.0, 0.3};
  SimScanSource scans{scene, lo, [&](double) { return pose; }, {}};
  const grid::LaserScan g = coop::to_grid_scan(*scans.next());
  const grid::Pose2 sensor = to_grid_pose(pose).compose({0.5, 0.0, 0.0});
  const auto points = g.points();
  ASSERT_GT(points.size(), 50U);
  for (const auto& p : points) {
    const Eigen::Vector2d w = sensor.apply(p);
    EXPECT_NEAR(w.x(), 20.0, 1e-3);
    EXPECT_LE(std::abs(w.y()), 10.0 + 1e-3);
  }
  EXPECT_NEAR(to_grid_pose(pose).x, 3.0, 1e-12);
  EXPECT_NEAR(to_grid_pose(pose).y, 1.0, 1e-12);
  const world::GroundPose back = to_ground_pose(to_grid_pose(pose));
  EXPECT_NEAR(back.x_m, pose.x_m, 1e-12);
  EXPECT_NEAR(back.z_m, pose.z_m, 1e-12);
  EXPECT_NEAR(back.heading_rad, pose.heading_rad, 1e-12);
}

TEST(SimGpsSource, FixesCarryThePapersBiasAroundTheTruePosition) {
  world::GpsOptions go;
  go.bias_offset_x_m = 8.0;
  go.bias_offset_z_m = 6.0;
  go.bias_sigma_m = 0.0;
  go.noise_sigma_m = 7.0;
  SimGpsSource gps{go, driving, {0.0, 0.2, 399.9}};
  EXPECT_NE(gps.describe().find("bias (8.0, 6.0)"), std::string::npos);
  double ex = 0.0;
  double ez = 0.0;
  int n = 0;
  while (const auto f = gps.next()) {
    EXPECT_NEAR(f->time_s, 0.2 * n, 1e-9);
    ex += f->x_m;
    ez += f->z_m - 2.0 * f->time_s;
    const Eigen::Vector2d g = coop::to_grid_xy(*f);
    EXPECT_DOUBLE_EQ(g.x(), f->z_m);
    EXPECT_DOUBLE_EQ(g.y(), f->x_m);
    ++n;
  }
  ASSERT_EQ(n, 2000);
  EXPECT_NEAR(ex / n, 8.0, 0.5);  // 7 / sqrt(2000) = 0.16 m standard error
  EXPECT_NEAR(ez / n, 6.0, 0.5);
}

}  // namespace
}  // namespace vergence::sim
