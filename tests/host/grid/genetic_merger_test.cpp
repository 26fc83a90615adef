#include "vergence/grid/genetic_merger.hpp"

#include "vergence/grid/world2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace vergence::grid {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Pose2 perturbed(const Pose2& truth, std::mt19937_64& rng, double xy_m, double theta_rad) {
  std::uniform_real_distribution<double> uxy(-xy_m, xy_m);
  std::uniform_real_distribution<double> uth(-theta_rad, theta_rad);
  return {truth.x + uxy(rng), truth.y + uxy(rng), wrap_angle(truth.theta + uth(rng))};
}

// The GA recovers a known transform within two cells and 1° from a prior off by up to
// ±30 m / ±30° (the paper's exaggerated GPS error).
TEST(GeneticMerger, RecoversKnownTransformFromThirtyMetreError) {
  std::mt19937_64 rng(42);
  int within = 0;
  const int cases = 4;
  for (int k = 0; k < cases; ++k) {
    const MergeCase c = make_merge_case(100 + static_cast<std::uint64_t>(k));
    const Pose2 prior = perturbed(c.truth_b_in_a, rng, 30.0, 30.0 * kDeg);
    GeneticMergerOptions ga;
    ga.seed = 7 + static_cast<std::uint64_t>(k);
    const GeneticResult r = merge_maps(c.a, c.b, prior, ga);
    const double dxy = std::hypot(r.b_in_a.x - c.truth_b_in_a.x, r.b_in_a.y - c.truth_b_in_a.y);
    const double dth = std::abs(wrap_angle(r.b_in_a.theta - c.truth_b_in_a.theta));
    std::printf("case %d: error %.3f m %.3f deg score %.3f gens %d evals %ld\n", k, dxy, dth / kDeg,
                r.score, r.generations, r.evaluations);
    if (dxy <= 2.0 * c.a.resolution_m() && dth <= 1.0 * kDeg) ++within;
  }
  EXPECT_EQ(within, cases);
}

}  // namespace
}  // namespace vergence::grid

namespace vergence::grid {
namespace {

TEST(GeneticMerger, ToleratesMovingObjectsAndPartialOverlap) {
  MergeCaseOptions o;
  o.partial_overlap = true;
  o.movers = 6;
  const MergeCase c = make_merge_case(21, o);
  std::mt19937_64 rng(5);
  const Pose2 prior = perturbed(c.truth_b_in_a, rng, 20.0, 20.0 * kDeg);
  const GeneticResult r = merge_maps(c.a, c.b, prior);
  EXPECT_LE(std::hypot(r.b_in_a.x - c.truth_b_in_a.x, r.b_in_a.y - c.truth_b_in_a.y), 0.5);
  EXPECT_LE(std::abs(wrap_angle(r.b_in_a.theta - c.truth_b_in_a.theta)), 1.0 * kDeg);
}

// Dynamic scheme: after convergence, the maps' frames move; the carried-over population, moved
// by the frame change, is right again after a few generations — and right at once, before any.
TEST(GeneticMerger, DynamicSchemeCarriesThePopulationAcrossFrameChanges) {
  const MergeCase c = make_merge_case(8);
  GeneticMerger ga;
  ga.initialise(c.truth_b_in_a.compose({12.0, -9.0, 0.2}));
  const MergeObjective f(c.a, c.b);
  ga.run(f);
  // B's local map is re-anchored 5 m ahead and 0.3 rad turned; A's 2 m to the side.
  const Pose2 delta_a{0.0, 2.0, 0.0};
  const Pose2 delta_b{5.0, 0.0, 0.3};
  auto reanchor = [](const OccupancyGrid& g, const Pose2& delta) {
    OccupancyGrid moved = g;
    moved.set_origin(delta.inverse().compose(g.origin()));
    return moved;
  };
  const OccupancyGrid a2 = reanchor(c.a, delta_a);
  const OccupancyGrid b2 = reanchor(c.b, delta_b);
  const Pose2 truth2 = delta_a.inverse().compose(c.truth_b_in_a).compose(delta_b);
  ga.move_population(delta_a, delta_b);
  EXPECT_NEAR(ga.best().pose.x, truth2.x, 0.5);
  EXPECT_NEAR(ga.best().pose.y, truth2.y, 0.5);
  const MergeObjective f2(a2, b2);
  const GeneticResult r = ga.run(f2, 5);
  EXPECT_EQ(r.generations, 5);
  EXPECT_LE(std::hypot(r.b_in_a.x - truth2.x, r.b_in_a.y - truth2.y), 2 * c.a.resolution_m());
  EXPECT_LE(std::abs(wrap_angle(r.b_in_a.theta - truth2.theta)), 1.0 * kDeg);
}

TEST(GeneticMerger, InitialPopulationSpansThePriorSpread) {
  GeneticMergerOptions o;
  o.population = 200;
  GeneticMerger ga(o);
  ga.initialise({10.0, -5.0, 0.5});
  double max_dx = 0.0;
  double max_dth = 0.0;
  for (const auto& ind : ga.population()) {
    EXPECT_LE(std::abs(ind.pose.x - 10.0), 30.0);
    EXPECT_LE(std::abs(wrap_angle(ind.pose.theta - 0.5)), 30.0 * kDeg + 1e-9);
    max_dx = std::max(max_dx, std::abs(ind.pose.x - 10.0));
    max_dth = std::max(max_dth, std::abs(wrap_angle(ind.pose.theta - 0.5)));
  }
  EXPECT_GT(max_dx, 25.0);
  EXPECT_GT(max_dth, 25.0 * kDeg);
  EXPECT_EQ(ga.population().size(), 200U);
}

}  // namespace
}  // namespace vergence::grid

namespace vergence::grid {
namespace {

bool within(const Pose2& est, const Pose2& truth, double xy_m, double theta_rad) {
  return std::hypot(est.x - truth.x, est.y - truth.y) <= xy_m &&
         std::abs(wrap_angle(est.theta - truth.theta)) <= theta_rad;
}

// Issue 19: on strongly inconsistent pairs (level 3: a third of A's walls missing, 12 blobs in
// B, partial overlap) from a ±10 m / ±30° prior, merge_maps (the robust objective) ends within
// 0.3 m and 1° of the truth on every pair; the paper's objective pushes B off A on some of them
// (the failure of the issue: far off, with a score near its unknown value 0.5).
TEST(GeneticMerger, RobustObjectiveMergesStronglyInconsistentPairs) {
  std::mt19937_64 rng(19);
  int robust_ok = 0;
  int paper_ok = 0;
  int paper_far_off = 0;
  const int cases = 16;
  for (int k = 0; k < cases; ++k) {
    const MergeCase c =
        make_merge_case(600 + static_cast<std::uint64_t>(k), inconsistency_level(3));
    const Pose2 prior = perturbed(c.truth_b_in_a, rng, 10.0, 30.0 * kDeg);
    GeneticMergerOptions ga;
    ga.seed = 3 + static_cast<std::uint64_t>(k);
    const GeneticResult r = merge_maps(c.a, c.b, prior, ga);
    const GeneticResult p = merge_maps(c.a, c.b, prior, ga, MergeObjectiveOptions{});
    std::printf("case %d: robust %.3f m score %.3f | paper %.3f m score %.3f\n", k,
                std::hypot(r.b_in_a.x - c.truth_b_in_a.x, r.b_in_a.y - c.truth_b_in_a.y), r.score,
                std::hypot(p.b_in_a.x - c.truth_b_in_a.x, p.b_in_a.y - c.truth_b_in_a.y), p.score);
    robust_ok += within(r.b_in_a, c.truth_b_in_a, 0.3, 1.0 * kDeg) ? 1 : 0;
    const bool p_ok = within(p.b_in_a, c.truth_b_in_a, 0.3, 1.0 * kDeg);
    paper_ok += p_ok ? 1 : 0;
    // A failure is far off on the plateau, not a near miss.
    paper_far_off +=
        (!p_ok && !within(p.b_in_a, c.truth_b_in_a, 5.0, 1.0) && std::abs(p.score - 0.5) < 0.05)
            ? 1
            : 0;
  }
  EXPECT_EQ(robust_ok, cases);
  EXPECT_LT(paper_ok, cases);
  EXPECT_EQ(paper_far_off, cases - paper_ok);
}

}  // namespace
}  // namespace vergence::grid
