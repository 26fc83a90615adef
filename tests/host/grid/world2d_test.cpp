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

namespace vergence::grid {
namespace {

int cells_above(const OccupancyGrid& g, double p) {
  int n = 0;
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix)
      n += g.probability(ix, iy) > p ? 1 : 0;
  }
  return n;
}

// Issue 19: the share of A's walls asked for is made unknown, in runs along the walls (most
// dropped cells have a dropped neighbour, which salt noise would not give), and B is untouched.
TEST(InconsistentMergeCase, DropsThatShareOfTheWallsInContiguousRuns) {
  const MergeCase clean = make_merge_case(31);
  MergeCaseOptions o;
  o.missing_wall_fraction = 0.3;
  const MergeCase c = make_merge_case(31, o);
  const int before = cells_above(clean.a, 0.6);
  EXPECT_EQ(c.walls_cells_before, before);
  EXPECT_NEAR(c.walls_dropped_cells, 0.3 * before, 1.0);
  EXPECT_NEAR(cells_above(c.a, 0.6), 0.7 * before, 1.0);
  EXPECT_EQ(c.b.log_odds_data(), clean.b.log_odds_data());
  int dropped = 0;
  int with_dropped_neighbour = 0;
  for (int iy = 0; iy < c.a.height(); ++iy) {
    for (int ix = 0; ix < c.a.width(); ++ix) {
      auto was_dropped = [&](int x, int y) {
        return c.a.in_bounds(x, y) && clean.a.probability(x, y) > 0.6 && !c.a.is_known(x, y);
      };
      if (!was_dropped(ix, iy)) continue;
      ++dropped;
      bool neighbour = false;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx)
          neighbour = neighbour || ((dx != 0 || dy != 0) && was_dropped(ix + dx, iy + dy));
      }
      with_dropped_neighbour += neighbour ? 1 : 0;
    }
  }
  EXPECT_EQ(dropped, c.walls_dropped_cells);
  EXPECT_GT(with_dropped_neighbour, 0.9 * dropped);

  MergeCaseOptions in_b = o;
  in_b.missing_walls_in_b = true;
  const MergeCase cb = make_merge_case(31, in_b);
  EXPECT_EQ(cb.a.log_odds_data(), clean.a.log_odds_data());
  EXPECT_NEAR(cells_above(cb.b, 0.6), 0.7 * cells_above(clean.b, 0.6), 1.0);
}

// The blobs stand where A's map is free, and B sees them: occupied cells of B on their outline
// where the clean B is free.
TEST(InconsistentMergeCase, BlobsStandInTheOtherMapsFreeSpace) {
  MergeCaseOptions o;
  o.blobs = 12;
  const MergeCase clean = make_merge_case(32);
  const MergeCase c = make_merge_case(32, o);
  ASSERT_EQ(c.blobs_world.size(), 12U * 4U);
  EXPECT_EQ(c.a.log_odds_data(), clean.a.log_odds_data());
  const Pose2 a_inv = c.a_start.inverse();
  const Pose2 b_inv = c.b_start.inverse();
  int seen_by_b = 0;
  for (std::size_t k = 0; k < c.blobs_world.size(); k += 4) {
    // The centre of the box: the mean of its corners.
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (std::size_t i = k; i < k + 4; ++i)
      centre += 0.25 * c.blobs_world[i].a;
    EXPECT_LT(c.a.probability_at(a_inv.apply(centre)), 0.4);
    EXPECT_NE(c.a.probability_at(a_inv.apply(centre)), 0.5);  // known: seen free by A
    // B's map holds an occupied cell at the middle of a side of the box, free in the clean B.
    bool seen = false;
    for (std::size_t i = k; i < k + 4 && !seen; ++i) {
      const Eigen::Vector2d mid = b_inv.apply(0.5 * (c.blobs_world[i].a + c.blobs_world[i].b));
      seen = c.b.probability_at(mid) > 0.6 && clean.b.probability_at(mid) < 0.5;
    }
    seen_by_b += seen ? 1 : 0;
  }
  EXPECT_GE(seen_by_b, 10);
}

TEST(InconsistentMergeCase, IsDeterministicBySeedAndLevelsGrowStronger) {
  const MergeCase x = make_merge_case(33, inconsistency_level(3));
  const MergeCase y = make_merge_case(33, inconsistency_level(3));
  EXPECT_EQ(x.a.log_odds_data(), y.a.log_odds_data());
  EXPECT_EQ(x.b.log_odds_data(), y.b.log_odds_data());
  const MergeCase z = make_merge_case(34, inconsistency_level(3));
  EXPECT_NE(x.b.log_odds_data(), z.b.log_odds_data());
  for (int level = 1; level < kInconsistencyLevels; ++level) {
    const MergeCaseOptions lo = inconsistency_level(level - 1);
    const MergeCaseOptions hi = inconsistency_level(level);
    EXPECT_LT(lo.missing_wall_fraction, hi.missing_wall_fraction);
    EXPECT_LT(lo.blobs, hi.blobs);
  }
  EXPECT_DOUBLE_EQ(inconsistency_level(0).missing_wall_fraction, 0.0);
  EXPECT_DOUBLE_EQ(inconsistency_level(0).pose_sigma_m, 0.0);
  for (int level = 1; level < kInconsistencyLevels; ++level) {
    EXPECT_TRUE(inconsistency_level(level).partial_overlap) << level;
    EXPECT_GT(inconsistency_level(level).pose_sigma_m, 0.0) << level;
    EXPECT_GT(inconsistency_level(level).laser.range_sigma_m, 0.0) << level;
  }
}

// Scans inserted off their poses, as a local SLAM's are: the walls smear over more cells, and
// the scans' own noise stays what it was (the same seed, the same ranges).
TEST(RenderMap, PoseErrorsThickenTheWalls) {
  World2D w;
  w.add_box({0.0, 0.0}, {10.0, 10.0});
  std::vector<Pose2> poses;
  for (int k = 0; k < 20; ++k)
    poses.push_back({-5.0 + 0.5 * k, 0.0, 0.0});
  const auto occupied = [](const OccupancyGrid& g) {
    int n = 0;
    for (int iy = 0; iy < g.height(); ++iy)
      for (int ix = 0; ix < g.width(); ++ix)
        n += g.probability(ix, iy) > 0.6 ? 1 : 0;
    return n;
  };
  const LaserSpec spec;
  const Pose2 origin{-12.0, -12.0, 0.0};
  const OccupancyGrid exact = render_map(w, poses, spec, 96, 96, 0.25, origin, 3);
  const OccupancyGrid again = render_map(w, poses, spec, 96, 96, 0.25, origin, 3);
  EXPECT_EQ(exact.log_odds_data(), again.log_odds_data());
  const OccupancyGrid smeared =
      render_map(w, poses, spec, 96, 96, 0.25, origin, 3, {}, 0.1, 0.75 * 3.14159265358979 / 180);
  EXPECT_GT(occupied(smeared), occupied(exact) * 11 / 10);
}

}  // namespace
}  // namespace vergence::grid
