#include "vergence/grid/moving_objects.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

// A return wrongly taken for moving (here: every return of a wall) is dropped from the scan, not
// made a beam without a return: inserting the filtered scan clears nothing behind the wall. (As
// a non-return it would clear the wall and the space behind it out to the maximum range.)
TEST(MovingObjects, DroppedBeamsClearNothingBehindTheirReturn) {
  World2D w;
  w.add_segment({{5.0, -5.0}, {5.0, 5.0}});
  LaserSpec spec;
  spec.beams = 91;
  spec.angle_min_rad = -0.5;
  spec.angle_max_rad = 0.5;
  OccupancyGrid map(80, 60, 0.25, {-5.0, -7.5, 0.0});
  const LaserScan scan = w.scan({0, 0, 0}, spec);
  map.insert_scan(scan, {0, 0, 0});
  const Eigen::Vector2i wall_cell = *map.cell_of({5.1, 0.0});
  const double wall = map.probability(wall_cell.x(), wall_cell.y());
  ASSERT_GT(wall, 0.6);
  MovingObjectDetection all_moving;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (!scan.is_return(i)) continue;
    all_moving.points.push_back({0, 0});
    all_moving.moving_point.push_back(true);
  }
  map.insert_scan(without_moving_points(scan, all_moving), {0, 0, 0});
  EXPECT_EQ(map.probability(wall_cell.x(), wall_cell.y()), wall) << "the wall stays";
  const auto behind = map.cell_of({8.0, 0.0});
  EXPECT_FALSE(map.is_known(behind->x(), behind->y())) << "behind the wall stays unknown";
}

// The detector's frame of the street: walls, a post on the sidewalk, a map of the empty street.
struct Street {
  World2D world;
  LaserSpec spec;
  OccupancyGrid map{160, 90, 0.2, {-16.0, -9.0, 0.0}};
  Street() {
    world.add_box({0.0, 0.0}, {15.0, 8.0});
    world.add_box({6.0, 4.0}, {0.2, 0.2});  // the post
    spec.beams = 720;
  }
};

MovingObjectOptions street_options() {
  MovingObjectOptions o;
  o.static_after_s = 1.0;
  o.static_margin_cells = 2;
  return o;
}

// A pose a few centimetres off puts the returns of walls and of a post on cells the map had
// seen free. The paper's test alone takes them for movers; the detector, which has seen those
// surfaces return for more than static_after_s, does not, and still finds the pedestrian.
TEST(MovingObjectDetector, ReturnsBesideStructureSeenForASecondAreNotMoving) {
  Street st;
  MovingObjectDetector detector{st.map, street_options()};
  double t = 0.0;
  for (; t < 1.5; t += 0.1) {
    const LaserScan scan = st.world.scan({0, 0, 0}, st.spec);
    const auto d = detector.detect(scan, {0, 0, 0}, st.map, t);
    EXPECT_TRUE(d.objects.empty()) << "t = " << t;
    st.map.insert_scan(without_moving_points(scan, d), {0, 0, 0});
  }
  const auto pedestrian = box_segments({3.0, -3.0}, {0.25, 0.25});
  const LaserScan scan = st.world.scan({0, 0, 0}, st.spec, nullptr, pedestrian);
  // Every return lands 35 cm off in x and in y: before the walls at x = -15 and y = -8.
  const Pose2 believed{0.35, 0.35, 0.0};
  EXPECT_GE(detect_moving_objects(scan, believed, st.map).objects.size(), 2U);  // walls too
  const auto d = detector.detect(scan, believed, st.map, t);
  ASSERT_EQ(d.objects.size(), 1U);
  EXPECT_NEAR(d.objects[0].centroid.x(), 3.0 - 0.25 + 0.35, 0.3);
  EXPECT_NEAR(d.objects[0].centroid.y(), -3.0 + 0.35, 0.35);
}

// A pedestrian already standing there at the first scan is mapped with the street; when it
// walks off, the paper's test with a static margin never sees it move (each step lands next
// to its own mapped cells, and is mapped in turn: with the outdoor sensor model a cell takes
// several misses to look free again). The detector sees it move within a few scans and keeps
// it, since it stands on cells that were free before it came.
TEST(MovingObjectDetector, APedestrianMappedAtTheStartIsSeenOnceItWalks) {
  Street st;
  MovingObjectDetector detector{st.map, street_options()};
  OccupancyGrid paper_map = st.map;
  MovingObjectOptions paper;
  paper.static_margin_cells = 1;
  InverseSensorModel outdoor;  // the campus's: a hit outweighs several grazing misses
  outdoor.prob_hit = 0.8;
  outdoor.prob_miss = 0.45;
  int detector_found = 0;
  int paper_found = 0;
  for (int k = 0; k < 20; ++k) {
    const double t = 0.1 * k;
    const double y = -4.0 + 0.12 * std::max(0, k - 3);  // stands, then walks at 1.2 m/s
    const auto pedestrian = box_segments({4.0, y}, {0.25, 0.25});
    const LaserScan scan = st.world.scan({0, 0, 0}, st.spec, nullptr, pedestrian);
    const auto d = detector.detect(scan, {0, 0, 0}, st.map, t);
    st.map.insert_scan(without_moving_points(scan, d), {0, 0, 0}, outdoor);
    const auto p =
        k == 0 ? MovingObjectDetection{} : detect_moving_objects(scan, {0, 0, 0}, paper_map, paper);
    paper_map.insert_scan(k == 0 ? scan : without_moving_points(scan, p), {0, 0, 0}, outdoor);
    if (k >= 10) {
      detector_found += d.objects.size() == 1 ? 1 : 0;
      paper_found += p.objects.empty() ? 0 : 1;
      for (const auto& o : d.objects)
        EXPECT_NEAR(o.centroid.y(), y, 0.4) << "k = " << k;
    }
  }
  EXPECT_EQ(detector_found, 10);
  EXPECT_EQ(paper_found, 0);
}

// Cells where a pedestrian stood still long enough to look static are structure only while the
// map holds them: once it has left and the map has seen them free, a pedestrian walking there
// is moving again.
TEST(MovingObjectDetector, APlaceVacatedAndSeenFreeIsNoStructure) {
  Street st;
  MovingObjectDetector detector{st.map, street_options()};
  double t = 0.0;
  const auto scan_with = [&](const std::vector<Segment>& extra) {
    const LaserScan scan = st.world.scan({0, 0, 0}, st.spec, nullptr, extra);
    const auto d = detector.detect(scan, {0, 0, 0}, st.map, t);
    st.map.insert_scan(without_moving_points(scan, d), {0, 0, 0});
    t += 0.1;
    return d;
  };
  for (int k = 0; k < 5; ++k)
    (void)scan_with({});
  const auto standing = box_segments({5.0, -2.0}, {0.25, 0.25});
  for (int k = 0; k < 25; ++k)
    (void)scan_with(standing);
  for (int k = 0; k < 5; ++k)
    (void)scan_with(standing);
  EXPECT_TRUE(scan_with(standing).objects.empty()) << "standing still for 3 s: static";
  for (int k = 0; k < 40; ++k)
    (void)scan_with({});  // gone; the map sees its place free
  const auto walking = box_segments({5.0, -2.1}, {0.25, 0.25});
  EXPECT_EQ(scan_with(walking).objects.size(), 1U);
}

TEST(MovingObjectDetector, RefusesAHistoryOfNoLengthAndAMapOfAnotherGeometry) {
  const OccupancyGrid geometry(10, 10, 0.25);
  EXPECT_THROW(MovingObjectDetector(geometry, MovingObjectOptions{}), std::invalid_argument);
  MovingObjectDetector detector{geometry, street_options()};
  EXPECT_THROW((void)detector.detect(LaserScan{}, {0, 0, 0}, OccupancyGrid(12, 10, 0.25), 0.0),
               std::invalid_argument);
}

// What the other vehicle reports on this vehicle's own body is this vehicle.
TEST(Fusion, ObjectsOnTheOwnFootprintAreDropped) {
  MovingObject on_rear;  // the rear of a 4.5 m × 1.8 m body facing +y, at (10, 5)
  on_rear.centroid = {10.1, 2.6};
  MovingObject beside;
  beside.centroid = {12.0, 5.0};
  const Pose2 body{10.0, 5.0, 3.14159265358979 / 2};
  const auto kept = objects_off({on_rear, beside}, body, {4.5, 1.8}, 0.5);
  ASSERT_EQ(kept.size(), 1U);
  EXPECT_EQ(kept[0].centroid, beside.centroid);
  EXPECT_EQ(objects_off({on_rear, beside}, body, {0.0, 0.0}, 0.5).size(), 2U);
}

}  // namespace
}  // namespace vergence::grid
