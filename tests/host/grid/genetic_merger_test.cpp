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
