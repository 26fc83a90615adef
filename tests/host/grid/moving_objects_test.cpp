#include "vergence/grid/moving_objects.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vergence::grid {
namespace {

World2D street() {
  World2D w;
  w.add_box({0.0, 0.0}, {15.0, 8.0});
  return w;
}

// The map is built without the pedestrian; a scan with the pedestrian in previously free space
// yields exactly one moving object at its place, and the walls are not moving.
TEST(MovingObjects, PointsOnPreviouslyFreeSpaceFormAMovingObject) {
  const World2D w = street();
  LaserSpec spec;
  spec.beams = 720;
  OccupancyGrid map(160, 90, 0.2, {-16.0, -9.0, 0.0});
  for (int k = 0; k < 3; ++k)
    map.insert_scan(w.scan({0, 0, 0}, spec), {0, 0, 0});
  const auto pedestrian = box_segments({5.0, 2.0}, {0.3, 0.3});
  const LaserScan scan = w.scan({0, 0, 0}, spec, nullptr, pedestrian);
  const MovingObjectDetection d = detect_moving_objects(scan, {0, 0, 0}, map);
  ASSERT_EQ(d.objects.size(), 1U);
  EXPECT_NEAR(d.objects[0].centroid.x(), 5.0 - 0.25, 0.3);
  EXPECT_NEAR(d.objects[0].centroid.y(), 2.0 - 0.1, 0.35);
  EXPECT_GE(d.objects[0].points, 3);
  // Without the pedestrian nothing moves.
  EXPECT_TRUE(detect_moving_objects(w.scan({0, 0, 0}, spec), {0, 0, 0}, map).objects.empty());
  // The filtered scan drops exactly the moving returns.
  const LaserScan stat = without_moving_points(scan, d);
  int dropped = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    dropped += scan.is_return(i) && !stat.is_return(i) ? 1 : 0;
  }
  int moving = 0;
  for (bool m : d.moving_point)
    moving += m ? 1 : 0;
  EXPECT_EQ(dropped, moving);
}

// Returns from a wall that land one cell off it, on a cell that grazing rays had cleared, are
// the wall again: with a static margin they are not moving; a pedestrian away from the walls
// still is.
TEST(MovingObjects, AStaticMarginKeepsReturnsNextToAWallStatic) {
  OccupancyGrid map(40, 40, 0.25, {-5.0, -5.0, 0.0});
  for (int ix = 0; ix < 40; ++ix) {
    for (int iy = 0; iy < 40; ++iy)
      map.set_probability(ix, iy, 0.1);  // seen free
  }
  for (int iy = 0; iy < 40; ++iy)
    map.set_probability(30, iy, 0.95);  // a wall at x = 2.5 .. 2.75
  // Five returns on the free cell just before the wall (x = 2.3) and five on a pedestrian in
  // the open (x = 0), from a sensor at (-4, 0) looking along +x.
  LaserScan scan;
  scan.angle_min_rad = -0.1;
  scan.angle_increment_rad = 0.01;
  scan.range_max_m = 30.0;
  for (int i = 0; i < 5; ++i)
    scan.ranges_m.push_back(static_cast<float>(6.3 / std::cos(-0.1 + 0.01 * i)));
  for (int i = 5; i < 10; ++i)
    scan.ranges_m.push_back(static_cast<float>(4.0 / std::cos(-0.1 + 0.01 * i)));
  const Pose2 sensor{-4.0, 0.0, 0.0};
  MovingObjectOptions o;
  o.segment_gap_m = 0.5;
  const auto plain = detect_moving_objects(scan, sensor, map, o);
  EXPECT_EQ(plain.objects.size(), 2U);  // the paper's test alone: both "move"
  o.static_margin_cells = 1;
  const auto margin = detect_moving_objects(scan, sensor, map, o);
  ASSERT_EQ(margin.objects.size(), 1U);
  EXPECT_NEAR(margin.objects[0].centroid.x(), 0.0, 0.05);
  for (int i = 0; i < 5; ++i)
    EXPECT_FALSE(margin.moving_point[static_cast<std::size_t>(i)]);
}

TEST(MovingObjectMap, CellsBecomeDynamicAtTheThreshold) {
  OccupancyGrid geometry(10, 10, 1.0);
  MovingObjectMap mom(geometry, 2);
  MovingObjectDetection d;
  d.points = {{3.5, 3.5}, {7.5, 1.5}};
  d.moving_point = {true, false};
  mom.add(d);
  EXPECT_EQ(mom.count(3, 3), 1);
  EXPECT_FALSE(mom.is_dynamic(3, 3));
  mom.add(d);
  EXPECT_TRUE(mom.is_dynamic_at({3.2, 3.9}));
  EXPECT_FALSE(mom.is_dynamic_at({7.5, 1.5}));
  EXPECT_FALSE(mom.is_dynamic_at({70.0, 1.5}));
}

TEST(Fusion, OtherVehiclesObjectsMoveIntoTheEgoFrameAndOverlapsAreOne) {
  MovingObject seen_by_both;
  seen_by_both.centroid = {10.0, 0.0};
  seen_by_both.min = {9.7, -0.3};
  seen_by_both.max = {10.3, 0.3};
  seen_by_both.points = 5;
  // The other vehicle's frame is at (20, 0) facing back (θ = π): its (10, 0) is our (10, 0).
  const Pose2 other_in_ego{20.0, 0.0, 3.14159265358979};
  MovingObject other_a = seen_by_both;  // same object in the other's frame
  MovingObject other_b;                 // hidden from us, 5 m further
  other_b.centroid = {5.0, 1.0};
  other_b.min = {4.8, 0.8};
  other_b.max = {5.2, 1.2};
  other_b.points = 4;
  const auto moved = transform_objects({other_a, other_b}, other_in_ego, 2U);
  ASSERT_EQ(moved.size(), 2U);
  EXPECT_NEAR(moved[1].centroid.x(), 15.0, 1e-9);
  EXPECT_NEAR(moved[1].centroid.y(), -1.0, 1e-9);
  EXPECT_LE(moved[1].min.y(), moved[1].max.y());
  const auto fused = fuse_moving_objects({seen_by_both}, moved);
  ASSERT_EQ(fused.size(), 2U);
  EXPECT_EQ(fused[0].sources, 3U);
  EXPECT_EQ(fused[0].points, 10);
  EXPECT_EQ(fused[1].sources, 2U);
}

}  // namespace
}  // namespace vergence::grid
