#include "vergence/grid/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vergence::grid {
namespace {

TEST(OccupancyGrid, StartsUnknownAtOneHalf) {
  const OccupancyGrid g(10, 8, 0.1, {-0.5, -0.4, 0.0});
  EXPECT_EQ(g.width(), 10);
  EXPECT_EQ(g.height(), 8);
  for (int iy = 0; iy < 8; ++iy) {
    for (int ix = 0; ix < 10; ++ix) {
      EXPECT_DOUBLE_EQ(g.probability(ix, iy), 0.5);
      EXPECT_FALSE(g.is_known(ix, iy));
    }
  }
}

TEST(OccupancyGrid, RejectsBadGeometry) {
  EXPECT_THROW(OccupancyGrid(0, 5, 0.1), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(5, 5, 0.0), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(5, 5, std::nan("")), std::invalid_argument);
}

TEST(OccupancyGrid, CellsAndMapFrameWithRotatedOrigin) {
  const OccupancyGrid g(20, 20, 0.5, {1.0, 2.0, 1.5707963267948966});
  // Cell (0, 0)'s centre is (0.25, 0.25) in the grid's own axes, rotated 90° into the map.
  const Eigen::Vector2d c = g.cell_center(0, 0);
  EXPECT_NEAR(c.x(), 1.0 - 0.25, 1e-12);
  EXPECT_NEAR(c.y(), 2.0 + 0.25, 1e-12);
  const auto cell = g.cell_of(g.cell_center(7, 3));
  ASSERT_TRUE(cell.has_value());
  EXPECT_EQ(cell->x(), 7);
  EXPECT_EQ(cell->y(), 3);
  EXPECT_FALSE(g.cell_of({1.0 + 1.0, 2.0}).has_value());  // behind the origin along -Y_grid
}

TEST(OccupancyGrid, BeamClearsAlongTheRayAndMarksTheHit) {
  OccupancyGrid g(100, 100, 0.1, {-5.0, -5.0, 0.0});
  LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 0.0;
  scan.range_min_m = 0.05;
  scan.range_max_m = 10.0;
  scan.ranges_m = {3.0F};
  for (int k = 0; k < 5; ++k)
    g.insert_scan(scan, {0.0, 0.0, 0.0});
  // Along +X from (0, 0) to (3, 0): free, then the hit cell occupied, beyond it unknown.
  for (double x = 0.05; x < 2.9; x += 0.1) {
    EXPECT_LT(g.probability_at({x, 0.05}), 0.2) << "x = " << x;
  }
  EXPECT_GT(g.probability_at({3.05, 0.05}), 0.9);
  EXPECT_DOUBLE_EQ(g.probability_at({3.5, 0.05}), 0.5);
  EXPECT_DOUBLE_EQ(g.probability_at({1.0, 1.0}), 0.5);  // off the beam
  // Clamped: probabilities stay inside [0, 1], never saturate to exactly 0 or 1.
  for (int k = 0; k < 100; ++k)
    g.insert_scan(scan, {0.0, 0.0, 0.0});
  EXPECT_LE(g.probability_at({3.05, 0.05}), 0.995);
  EXPECT_GE(g.probability_at({1.0, 0.05}), 0.005);
}

TEST(OccupancyGrid, NoReturnClearsToMaxRangeOnlyWhenAsked) {
  OccupancyGrid g(100, 100, 0.1, {-5.0, -5.0, 0.0});
  LaserScan scan;
  scan.range_min_m = 0.05;
  scan.range_max_m = 2.0;
  scan.ranges_m = {std::numeric_limits<float>::infinity()};
  InverseSensorModel keep;
  keep.clear_no_return = false;
  g.insert_scan(scan, {0.0, 0.0, 0.0}, keep);
  EXPECT_DOUBLE_EQ(g.probability_at({1.0, 0.05}), 0.5);
  g.insert_scan(scan, {0.0, 0.0, 0.0});
  EXPECT_LT(g.probability_at({1.0, 0.05}), 0.5);
  EXPECT_DOUBLE_EQ(g.probability_at({2.5, 0.05}), 0.5);
}

TEST(OccupancyGrid, RaysLeavingTheGridAreClippedWithoutCrashing) {
  OccupancyGrid g(10, 10, 0.1, {0.0, 0.0, 0.0});
  LaserScan scan;
  scan.angle_min_rad = -3.0;
  scan.angle_increment_rad = 0.1;
  scan.range_min_m = 0.0;
  scan.range_max_m = 100.0;
  scan.ranges_m.assign(61, 50.0F);
  g.insert_scan(scan, {0.5, 0.5, 0.3});
  g.insert_scan(scan, {-20.0, 7.0, 0.0});  // sensor outside the grid
  EXPECT_LT(g.probability(5, 5), 0.5);
}

TEST(LaserScan, PointsSkipNonReturns) {
  LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = std::numbers::pi / 2.0;
  scan.range_min_m = 0.1;
  scan.range_max_m = 10.0;
  scan.ranges_m = {1.0F, std::nanf(""), 2.0F, 20.0F};
  const auto pts = scan.points();
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_NEAR(pts[0].x(), 1.0, 1e-9);
  EXPECT_NEAR(pts[1].x(), -2.0, 1e-9);
  EXPECT_NEAR(pts[1].y(), 0.0, 1e-6);
}

}  // namespace
}  // namespace vergence::grid
