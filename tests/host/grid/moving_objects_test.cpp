#include "vergence/grid/moving_objects.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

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
