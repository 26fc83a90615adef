// The genetic algorithm of §III-B that maximises the merging objective over the relative pose
// of two maps, and its dynamic scheme (§III-C). One generation:
//   1. fitness of every individual (the objective);
//   2. the mean fitness splits the population into an elite (>= mean) and an inferior group;
//   3. elite mutation: the best individual is mutated many times, and the best of the mutants
//      replaces it when better;
//   4. the other elites are mutated (a mutant replaces its parent when better);
//   5. the inferior group is replaced by copies of the best, then crossed with random elites —
//      crossover I (position of one, orientation of the other) or crossover II (a random linear
//      combination) — and mutated;
//   6. re-initialisation: a fraction of the inferior slots is drawn afresh around the prior, to
//      keep diversity.
// Every individual stays inside the prior's window (± init_spread): beyond it B lies on A's
// unknown space, a plateau of the objective that would otherwise attract the population.
// Dynamic scheme: between periods the population is kept and moved by the change of the local
// map frames (move_population), so a few generations per period keep it converged.
#pragma once

#include "vergence/grid/merge_objective.hpp"
#include "vergence/grid/pose2.hpp"

#include <cstdint>
#include <random>
#include <vector>

namespace vergence::grid {

struct GeneticMergerOptions {
  int population = 120;
  double init_spread_xy_m = 30.0;            // ± around the prior (the paper exaggerates to 30 m)
  double init_spread_theta_rad = 0.5235988;  // ± 30°
  int max_generations = 120;
  int best_mutations = 30;           // mutants of the best individual per generation
  double crossover_fraction = 0.5;   // of the inferior slots
  double reinit_fraction = 0.15;     // of the inferior slots
  double mutation_xy_start_m = 3.0;  // mutation σ, annealed geometrically ...
  double mutation_xy_end_m = 0.05;
  double mutation_theta_start_rad = 0.08;
  double mutation_theta_end_rad = 0.002;
  int anneal_generations = 80;  // ... over this many generations, then held
  int stall_generations = 20;   // stop after this many without improvement (finest)
  double stall_tolerance = 1e-5;
  // Re-initialisation when stuck: a run (until stall) that ends, on a stall or at
  // max_generations, within plateau_margin of the objective's plateau (B on A's unknown space) or
  // below it starts again from a fresh population, keeping its best individual, up to this many
  // times.
  int restarts = 3;
  double plateau_margin = 0.05;
  std::uint64_t seed = 1;
};

struct Individual {
  Pose2 pose;
  double fitness = 0.0;
};

struct GeneticResult {
  Pose2 b_in_a;              // best pose of B's frame in A's frame
  double score = 0.0;        // objective (of the objective's kind, level 0) of the best
  double paper_score = 0.0;  // the paper's mean occupancy of A at B's points, at the best
  int generations = 0;       // run in this call
  int restarts = 0;          // re-initialisations because the run was stuck on the plateau
  long evaluations = 0;      // objective evaluations in this call
};

class GeneticMerger {
 public:
  explicit GeneticMerger(GeneticMergerOptions options = {});

  // A fresh population uniformly within the spread around `prior` (which is kept as one member).
  void initialise(const Pose2& prior);
  bool initialised() const { return !population_.empty(); }

  // Runs up to `generations` generations (<= 0: options.max_generations, stopping on stall).
  GeneticResult run(const MergeObjective& objective, int generations = 0);

  // Dynamic scheme: A's local map frame moved by `delta_a` (new frame in the old one) and B's
  // by `delta_b`; every individual becomes delta_a⁻¹ ∘ pose ∘ delta_b.
  void move_population(const Pose2& delta_a, const Pose2& delta_b);

  const std::vector<Individual>& population() const { return population_; }
  const Individual& best() const { return population_.front(); }
  int age() const { return age_; }

 private:
  int level_for_age(const MergeObjective& objective) const;
  Pose2 mutate(const Pose2& p, double scale);
  Pose2 clamp_to_window(const Pose2& p) const;
  Pose2 random_around_prior();
  void evaluate_all(const MergeObjective& objective, int level, long& evaluations);

  GeneticMergerOptions options_;
  std::mt19937_64 rng_;
  Pose2 prior_{};
  std::vector<Individual> population_;  // sorted, best first, after each generation
  int age_ = 0;                         // generations since initialise()
  int level_ = -1;                      // level the fitness values were computed at
};

// One-shot offline merge: objective + GA from `prior`; time measured by the caller. The robust
// objective by default (issue 19); pass MergeObjectiveOptions{} for the paper's.
GeneticResult merge_maps(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& prior,
                         const GeneticMergerOptions& ga = {},
                         const MergeObjectiveOptions& objective = MergeObjectiveOptions::robust());

}  // namespace vergence::grid
