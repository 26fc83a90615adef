// A laser log made in a block world (grid/world2d.hpp), for the tests and the benchmark of the
// log SLAM: a robot driving the road, 0.3 m a scan (5 Hz), straight then in a gentle left turn
// (0.004 rad a scan after the first half), its laser 361 beams over 180° (30 m, σ 1 cm; a beam
// that hits nothing reads the maximum range) and its odometry with 2 % slip and heading noise.
#pragma once

#include <cmath>
#include <numbers>
#include <random>

#include "vergence/grid/laser_log.hpp"
#include "vergence/grid/world2d.hpp"

namespace vergence::grid::testing {

inline LaserLog block_world_log(std::uint64_t seed, int scans) {
  const World2D world = make_block_world(seed);
  LaserSpec spec;
  spec.beams = 361;
  spec.angle_min_rad = -std::numbers::pi / 2;
  spec.angle_max_rad = std::numbers::pi / 2;
  spec.range_max_m = 30.0;
  spec.range_sigma_m = 0.01;
  std::mt19937_64 rng{seed};
  std::normal_distribution<double> slip{0.0, 0.02};
  LaserLog log;
  log.file = "block";
  log.laser = "ROBOTLASER1";
  Pose2 truth{-30.0, 0.0, 0.0};
  Pose2 odometry = truth;
  for (int i = 0; i < scans; ++i) {
    const double t = 0.2 * i;
    const Pose2 step{0.3, 0.0, i < scans / 2 ? 0.0 : 0.004};
    truth = truth.compose(step);
    odometry = odometry.compose({step.x * (1.0 + slip(rng)), 0.0, step.theta + 0.3 * slip(rng)});
    const LaserScan g = world.scan(truth, spec, &rng);
    LogScan s;
    s.t_s = t;
    s.angle_min_rad = g.angle_min_rad;
    s.angle_increment_rad = g.angle_increment_rad;
    s.max_range_m = spec.range_max_m;
    for (const float r : g.ranges_m)
      s.ranges_m.push_back(std::isfinite(r) ? r : static_cast<float>(spec.range_max_m));
    s.odometry = odometry;
    log.scans.push_back(std::move(s));
    log.odometry.push_back({t, odometry});
  }
  return log;
}

}  // namespace vergence::grid::testing
