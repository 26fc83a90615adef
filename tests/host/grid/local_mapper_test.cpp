#include "vergence/grid/local_mapper.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vergence::grid {
namespace {

// The vehicle drives along the road of a block world with biased, noisy odometry; the corrected
// poses stay close to the truth while dead reckoning drifts away.
TEST(LocalMapper, CorrectsDriftingOdometry) {
  const World2D world = make_block_world(5);
  LocalMapperOptions opt;
  opt.width_cells = 400;
  opt.height_cells = 200;
  opt.resolution_m = 0.25;
  LocalMapper mapper(opt);
  LaserSpec spec;
  spec.range_sigma_m = 0.02;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose2 start{-40.0, 0.5, 0.0};
  Pose2 truth = start;
  Pose2 dead_reckoning{};
  for (int k = 0; k < 40; ++k) {
    const Pose2 step{1.0, 0.0, 0.01 * std::sin(0.2 * k)};
    Pose2 odom = step;
    if (k > 0) {
      truth = truth.compose(step);
      odom = {step.x * 1.04 + 0.02 * n(rng), 0.02 * n(rng), step.theta + 0.01 + 0.003 * n(rng)};
      dead_reckoning = dead_reckoning.compose(odom);
    } else {
      odom = {};
    }
    const LaserScan scan = world.scan(truth, spec, &rng);
    mapper.add_scan(scan, odom);
  }
  const Pose2 truth_in_map = start.inverse().compose(truth);
  const double err = std::hypot(mapper.pose().x - truth_in_map.x, mapper.pose().y - truth_in_map.y);
  const double dr_err =
      std::hypot(dead_reckoning.x - truth_in_map.x, dead_reckoning.y - truth_in_map.y);
  EXPECT_LT(err, 0.5);
  EXPECT_LT(err, dr_err / 3.0);
  EXPECT_LT(std::abs(wrap_angle(mapper.pose().theta - truth_in_map.theta)), 0.01);
  EXPECT_GT(dr_err, 1.0);  // the test is meaningful: odometry alone is far off
  EXPECT_EQ(mapper.scans_inserted(), 40);
  // The corrected increment of the last step is one metre forward.
  EXPECT_NEAR(mapper.corrected_increment().x, 1.0, 0.15);
}

}  // namespace
}  // namespace vergence::grid
