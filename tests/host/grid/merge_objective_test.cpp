#include "vergence/grid/merge_objective.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

namespace vergence::grid {
namespace {

// The best pose of the paper's objective at least 20 m from the truth: B pushed off A.
Pose2 best_paper_pose_far_from_truth(const MergeCase& c, const MergeObjective& paper) {
  Pose2 best = c.truth_b_in_a;
  double best_score = -1.0;
  for (double dx = -50.0; dx <= 50.0; dx += 5.0) {
    for (double dy = -50.0; dy <= 50.0; dy += 5.0) {
      for (double dth = -0.5; dth <= 0.51; dth += 0.25) {
        if (std::hypot(dx, dy) < 20.0) continue;
        const Pose2 q = c.truth_b_in_a.compose({dx, dy, dth});
        const double s = paper.evaluate(q);
        if (s > best_score) {
          best_score = s;
          best = q;
        }
      }
    }
  }
  return best;
}

// Issue 19, the failure itself: on a strongly inconsistent pair (a third of A's walls missing,
// 12 blobs in B, partial overlap) the paper's objective scores B pushed off A (on unknown space,
// 0.5 a point) above the true pose; the robust one scores the truth above it, at every level.
TEST(MergeObjective, RobustPrefersTheTruthWhereThePaperPrefersUnknownSpace) {
  for (std::uint64_t seed : {41U, 43U}) {
    const MergeCase c = make_merge_case(seed, inconsistency_level(3));
    const MergeObjective paper(c.a, c.b);
    const MergeObjective robust(c.a, c.b, MergeObjectiveOptions::robust());
    const Pose2 pushed = best_paper_pose_far_from_truth(c, paper);
    EXPECT_GT(paper.evaluate(pushed), paper.evaluate(c.truth_b_in_a)) << seed;
    EXPECT_GT(paper.evaluate({1e4, 1e4, 0.0}), paper.evaluate(c.truth_b_in_a)) << seed;
    for (int level = 0; level < robust.levels(); ++level) {
      EXPECT_GT(robust.evaluate(c.truth_b_in_a, level), robust.evaluate(pushed, level) + 0.05)
          << seed << " level " << level;
    }
    EXPECT_DOUBLE_EQ(robust.evaluate({1e4, 1e4, 0.0}), 0.0);
    EXPECT_DOUBLE_EQ(robust.plateau(), 0.0);
  }
}

TEST(MergeObjective, RobustTruthScoresAboveEveryPerturbationAtTheFinestLevel) {
  const MergeCase c = make_merge_case(44, inconsistency_level(3));
  const MergeObjective f(c.a, c.b, MergeObjectiveOptions::robust());
  const double best = f.evaluate(c.truth_b_in_a);
  for (const Pose2& d : {Pose2{0.5, 0, 0}, Pose2{0, -0.5, 0}, Pose2{0, 0, 0.02},
                         Pose2{0.25, 0.25, 0}, Pose2{5.0, 5.0, 0.2}}) {
    EXPECT_GT(best, f.evaluate(c.truth_b_in_a.compose(d))) << d.x << " " << d.y << " " << d.theta;
  }
}

// Points of B on A's free space cost, on occupied space score, on unknown space count nothing;
// the mean is over all the points, so moving B's points off A only loses.
TEST(MergeObjective, RobustRewardsOccupiedPenalisesFreeIgnoresUnknown) {
  OccupancyGrid a(20, 20, 1.0);
  for (int iy = 0; iy < 20; ++iy) {
    for (int ix = 0; ix < 10; ++ix)
      a.set_probability(ix, iy, 0.1);  // the west half free, the east half unknown
  }
  a.set_probability(5, 5, 0.9);
  OccupancyGrid b(20, 20, 1.0);
  b.set_probability(5, 5, 0.9);
  MergeObjectiveOptions o = MergeObjectiveOptions::robust();
  o.symmetric = false;
  const MergeObjective f(a, b, o);
  ASSERT_EQ(f.point_count(), 1U);
  EXPECT_NEAR(f.evaluate({}), probability_of(log_odds_of(0.9)) * 2.0 - 1.0, 1e-5);
  EXPECT_NEAR(f.evaluate({-3.0, 0.0, 0.0}), -o.free_penalty * 0.8, 1e-5);  // on free space
  EXPECT_DOUBLE_EQ(f.evaluate({10.0, 0.0, 0.0}), 0.0);                     // on unknown
  // Beside the wall (its 3 × 3 neighbourhood is not all free): not penalised.
  EXPECT_DOUBLE_EQ(f.evaluate({1.0, 0.0, 0.0}), 0.0);
}

// The paper's scheme stays as it was: the default kind, and its sum and mean whatever the kind.
TEST(MergeObjective, ThePapersNumbersDoNotDependOnTheKind) {
  const MergeCase c = make_merge_case(3);
  const MergeObjective paper(c.a, c.b);
  const MergeObjective robust(c.a, c.b, MergeObjectiveOptions::robust());
  EXPECT_EQ(paper.kind(), MergeObjectiveKind::paper);
  EXPECT_EQ(MergeObjectiveOptions{}.kind, MergeObjectiveKind::paper);
  for (const Pose2& d : {Pose2{}, Pose2{1.0, -2.0, 0.1}, Pose2{30.0, 0.0, 0.0}}) {
    const Pose2 q = c.truth_b_in_a.compose(d);
    EXPECT_DOUBLE_EQ(robust.sum(q), paper.sum(q));
    EXPECT_DOUBLE_EQ(robust.paper_score(q), paper.evaluate(q));
    EXPECT_NE(robust.evaluate(q), paper.evaluate(q));
  }
  EXPECT_DOUBLE_EQ(paper.plateau(), 0.5);
}

}  // namespace
}  // namespace vergence::grid
