#include "vergence/grid/scan_matcher.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace vergence::grid {
namespace {

World2D room() {
  World2D w;
  w.add_box({0.0, 0.0}, {10.0, 7.0});
  w.add_box({4.0, 2.0}, {1.0, 0.5}, 0.3);
  w.add_box({-5.0, -3.0}, {0.7, 1.2});
  w.add_box({-2.0, 4.0}, {0.4, 0.4});
  return w;
}

// A map made from the true pose; a second scan from a known offset pose is matched starting
// from a wrong prediction and must land on the truth.
TEST(ScanMatcher, RecoversAKnownOffset) {
  const World2D w = room();
  LaserSpec spec;
  OccupancyGrid map(120, 100, 0.2, {-12.0, -10.0, 0.0});
  for (int k = 0; k < 3; ++k)
    map.insert_scan(w.scan({0.0, 0.0, 0.0}, spec), {0.0, 0.0, 0.0});
  ScanMatcher m;
  m.set_map(map);
  const Pose2 truth{0.6, -0.4, 0.05};
  const auto points = w.scan(truth, spec).points();
  const Pose2 predicted{0.3, -0.15, 0.0};  // odometry off by 0.25 m, 0.25 m and 3°
  const MatchResult r = m.match(points, predicted);
  EXPECT_NEAR(r.pose.x, truth.x, 0.1);
  EXPECT_NEAR(r.pose.y, truth.y, 0.1);
  EXPECT_NEAR(r.pose.theta, truth.theta, 0.01);
  EXPECT_GT(r.log_likelihood, m.log_likelihood(points, predicted));
  EXPECT_GT(r.points_used, 100);
}

// The field updated around a change is the field rebuilt whole (with the same saturation): the
// log SLAM's speed on a large map must not change what it matches against.
TEST(ScanMatcher, AFieldUpdatedAroundAChangeIsTheFieldRebuiltWhole) {
  const World2D w = room();
  LaserSpec spec;
  ScanMatcherOptions o;
  o.saturation_sigmas = 5.0;
  OccupancyGrid map(120, 100, 0.2, {-12.0, -10.0, 0.0});
  map.insert_scan(w.scan({-6.0, 0.0, 0.0}, spec), {-6.0, 0.0, 0.0});
  ScanMatcher updated{o};
  updated.set_map(map);
  // A new obstacle appears (and the scan clears some space): only a box around it changes.
  World2D more = w;
  more.add_box({6.0, -4.0}, {0.5, 0.5});
  const OccupancyGrid before = map;
  map.insert_scan(more.scan({5.0, -2.0, -0.5}, spec), {5.0, -2.0, -0.5});
  int x0 = map.width(), y0 = map.height(), x1 = -1, y1 = -1;
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x)
      if ((map.probability(x, y) > o.occupied_threshold) !=
          (before.probability(x, y) > o.occupied_threshold)) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
  ASSERT_GE(x1, 0) << "the scan changed obstacles";
  ASSERT_LT((x1 - x0 + 1) * (y1 - y0 + 1), map.width() * map.height()) << "a part of the map";
  updated.update_map(map, cv::Rect{x0, y0, x1 - x0 + 1, y1 - y0 + 1});
  ScanMatcher rebuilt{o};
  rebuilt.set_map(map);
  // Every cell of the map, as a point seen from the origin.
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x) {
      const std::vector<Eigen::Vector2d> p{
          map.origin().apply({(x + 0.5) * map.resolution_m(), (y + 0.5) * map.resolution_m()})};
      ASSERT_EQ(updated.log_likelihood(p, {}), rebuilt.log_likelihood(p, {})) << x << ", " << y;
    }
}

TEST(ScanMatcher, TruePoseIsMoreLikelyThanPerturbedOnes) {
  const World2D w = room();
  LaserSpec spec;
  OccupancyGrid map(120, 100, 0.2, {-12.0, -10.0, 0.0});
  map.insert_scan(w.scan({1.0, 1.0, 0.5}, spec), {1.0, 1.0, 0.5});
  ScanMatcher m;
  m.set_map(map);
  const Pose2 truth{1.5, 0.8, 0.4};
  const auto pts = w.scan(truth, spec).points();
  const double l0 = m.log_likelihood(pts, truth);
  for (const Pose2& d : {Pose2{0.4, 0, 0}, Pose2{0, -0.4, 0}, Pose2{0, 0, 0.05}}) {
    EXPECT_GT(l0, m.log_likelihood(pts, truth.compose(d)));
  }
}

TEST(ScanMatcher, WithoutAMapReturnsThePrediction) {
  const ScanMatcher m;
  const MatchResult r = m.match({{1.0, 0.0}}, {1.0, 2.0, 0.3});
  EXPECT_DOUBLE_EQ(r.pose.x, 1.0);
  EXPECT_DOUBLE_EQ(r.pose.y, 2.0);
  EXPECT_EQ(r.points_used, 0);
}

}  // namespace
}  // namespace vergence::grid
