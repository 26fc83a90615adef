#include "vergence/grid/merge_objective.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

namespace vergence::grid {
namespace {

TEST(LocalMaximumCells, PicksOccupiedCellsNotBelowTheirNeighbours) {
  OccupancyGrid g(5, 5, 1.0);
  g.set_probability(2, 2, 0.9);
  g.set_probability(3, 2, 0.7);   // above threshold but next to a higher cell
  g.set_probability(0, 0, 0.55);  // below threshold
  g.set_probability(4, 4, 0.8);
  const auto pts = local_maximum_cells(g, 0.6);
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_DOUBLE_EQ(pts[0].x(), 2.5);
  EXPECT_DOUBLE_EQ(pts[0].y(), 2.5);
  EXPECT_DOUBLE_EQ(pts[1].x(), 4.5);
}

TEST(MergeObjective, TruthScoresAboveEveryPerturbationAtTheFinestLevel) {
  const MergeCase c = make_merge_case(3);
  const MergeObjective f(c.a, c.b);
  ASSERT_GT(f.point_count(), 500U);
  EXPECT_EQ(f.levels(), 4);
  const double best = f.evaluate(c.truth_b_in_a);
  EXPECT_GT(best, 0.7);
  EXPECT_NEAR(f.sum(c.truth_b_in_a), best * static_cast<double>(f.point_count()), 1e-6);
  for (const Pose2& d :
       {Pose2{1.0, 0, 0}, Pose2{0, -1.0, 0}, Pose2{0, 0, 0.03}, Pose2{10.0, 5.0, 0.3}}) {
    EXPECT_GT(best, f.evaluate(c.truth_b_in_a.compose(d))) << d.x << " " << d.y << " " << d.theta;
  }
  // The coarse levels are smooth: 1.5 m off still scores close to the truth there.
  const int coarse = f.levels() - 1;
  EXPECT_GT(f.evaluate(c.truth_b_in_a.compose({1.5, 0, 0}), coarse),
            0.8 * f.evaluate(c.truth_b_in_a, coarse));
}

TEST(MergeObjective, MapBOutsideMapAScoresTheUnknownValue) {
  const MergeCase c = make_merge_case(4);
  MergeObjectiveOptions o;
  o.unknown_value = 0.5;
  const MergeObjective f(c.a, c.b, o);
  EXPECT_DOUBLE_EQ(f.evaluate({1e4, 1e4, 0.0}), 0.5);
}

}  // namespace
}  // namespace vergence::grid
