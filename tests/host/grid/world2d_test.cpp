#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vergence::grid {
namespace {

TEST(World2D, RaysHitTheNearestWall) {
  World2D w;
  w.add_box({0.0, 0.0}, {5.0, 3.0});
  EXPECT_NEAR(w.cast({0, 0}, {1, 0}, 100.0), 5.0, 1e-12);
  EXPECT_NEAR(w.cast({0, 0}, {0, -1}, 100.0), 3.0, 1e-12);
  EXPECT_TRUE(std::isinf(w.cast({0, 0}, {1, 0}, 4.0)));
  const auto extra = box_segments({2.0, 0.0}, {0.5, 0.5});
  EXPECT_NEAR(w.cast({0, 0}, {1, 0}, 100.0, extra), 1.5, 1e-12);
}

TEST(World2D, ScanBeamsAreInTheSensorFrame) {
  World2D w;
  w.add_box({0.0, 0.0}, {5.0, 5.0});
  LaserSpec spec;
  spec.beams = 5;
  spec.angle_min_rad = -1.5707963267948966;
  spec.angle_max_rad = 1.5707963267948966;
  const LaserScan s = w.scan({1.0, 0.0, 1.5707963267948966}, spec);
  ASSERT_EQ(s.ranges_m.size(), 5U);
  EXPECT_NEAR(s.ranges_m[2], 5.0F, 1e-5F);  // straight ahead = +Y in the world
  EXPECT_NEAR(s.ranges_m[0], 4.0F, 1e-5F);  // right = +X
  EXPECT_NEAR(s.ranges_m[4], 6.0F, 1e-5F);  // left = -X
}

TEST(MergeCase, TruthIsTheRelativePoseOfTheFrames) {
  const MergeCase c = make_merge_case(1);
  const Pose2 t = c.a_start.inverse().compose(c.b_start);
  EXPECT_DOUBLE_EQ(c.truth_b_in_a.x, t.x);
  EXPECT_EQ(c.a.width(), 400);
  EXPECT_EQ(c.b.height(), 400);
  // A wall of the world seen by both is occupied in both maps at the corresponding places.
  int agree = 0;
  int occupied_b = 0;
  for (int iy = 0; iy < c.b.height(); ++iy) {
    for (int ix = 0; ix < c.b.width(); ++ix) {
      if (c.b.probability(ix, iy) < 0.6) continue;
      ++occupied_b;
      agree += c.a.probability_at(c.truth_b_in_a.apply(c.b.cell_center(ix, iy))) > 0.6 ? 1 : 0;
    }
  }
  EXPECT_GT(occupied_b, 500);
  EXPECT_GT(agree, occupied_b / 2);
}

}  // namespace
}  // namespace vergence::grid
