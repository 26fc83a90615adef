#include "vergence/grid/genetic_merger.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::grid {

GeneticMerger::GeneticMerger(GeneticMergerOptions options)
    : options_(options), rng_(options.seed) {}

Pose2 GeneticMerger::random_around_prior() {
  std::uniform_real_distribution<double> uxy(-options_.init_spread_xy_m, options_.init_spread_xy_m);
  std::uniform_real_distribution<double> uth(-options_.init_spread_theta_rad,
                                             options_.init_spread_theta_rad);
  return {prior_.x + uxy(rng_), prior_.y + uxy(rng_), wrap_angle(prior_.theta + uth(rng_))};
}

void GeneticMerger::initialise(const Pose2& prior) {
  prior_ = prior;
  population_.clear();
  population_.push_back({prior, 0.0});
  while (static_cast<int>(population_.size()) < std::max(4, options_.population)) {
    population_.push_back({random_around_prior(), 0.0});
  }
  age_ = 0;
  level_ = -1;
}

Pose2 GeneticMerger::clamp_to_window(const Pose2& p) const {
  // The search stays inside the prior's window: outside it every pose of B lands on A's unknown
  // space, whose flat objective would otherwise draw the population away.
  const double dth = std::clamp(wrap_angle(p.theta - prior_.theta), -options_.init_spread_theta_rad,
                                options_.init_spread_theta_rad);
  return {
      std::clamp(p.x, prior_.x - options_.init_spread_xy_m, prior_.x + options_.init_spread_xy_m),
      std::clamp(p.y, prior_.y - options_.init_spread_xy_m, prior_.y + options_.init_spread_xy_m),
      wrap_angle(prior_.theta + dth)};
}

Pose2 GeneticMerger::mutate(const Pose2& p, double scale) {
  const double t =
      std::min(1.0, static_cast<double>(age_) / std::max(1, options_.anneal_generations));
  const double sxy = options_.mutation_xy_start_m *
                     std::pow(options_.mutation_xy_end_m / options_.mutation_xy_start_m, t);
  const double sth =
      options_.mutation_theta_start_rad *
      std::pow(options_.mutation_theta_end_rad / options_.mutation_theta_start_rad, t);
  std::normal_distribution<double> n(0.0, 1.0);
  return clamp_to_window({p.x + scale * sxy * n(rng_), p.y + scale * sxy * n(rng_),
                          wrap_angle(p.theta + scale * sth * n(rng_))});
}

int GeneticMerger::level_for_age(const MergeObjective& objective) const {
  // Coarse to fine over the first 60 % of the annealing; the finest level afterwards.
  const int coarse = objective.levels() - 1;
  if (coarse <= 0) return 0;
  const double t = static_cast<double>(age_) / (0.6 * std::max(1, options_.anneal_generations));
  return std::clamp(coarse - static_cast<int>(std::floor(t * (coarse + 1))), 0, coarse);
}

void GeneticMerger::evaluate_all(const MergeObjective& objective, int level, long& evaluations) {
  for (auto& ind : population_)
    ind.fitness = objective.evaluate(ind.pose, level);
  evaluations += static_cast<long>(population_.size());
  std::sort(population_.begin(), population_.end(),
            [](const Individual& a, const Individual& b) { return a.fitness > b.fitness; });
  level_ = level;
}

GeneticResult GeneticMerger::run(const MergeObjective& objective, int generations) {
  GeneticResult result;
  if (population_.empty()) initialise(prior_);
  const bool until_stall = generations <= 0;
  const int budget = until_stall ? options_.max_generations : generations;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double last_best = -1.0;
  int stall = 0;
  const auto n = population_.size();
  for (int g = 0; g < budget; ++g) {
    // 1. Fitness (re-evaluated whenever the level changes or the population was moved).
    const int level = level_for_age(objective);
    if (level != level_) evaluate_all(objective, level, result.evaluations);

    // 2. The mean splits the elite from the inferior group.
    double mean = 0.0;
    for (const auto& ind : population_)
      mean += ind.fitness;
    mean /= static_cast<double>(n);
    std::size_t n_elite = 1;
    while (n_elite < n && population_[n_elite].fitness >= mean)
      ++n_elite;

    // 3. Elite mutation: the best mutated many times (half of the mutants at a finer scale).
    Individual best = population_.front();
    for (int k = 0; k < options_.best_mutations; ++k) {
      const Pose2 m = mutate(population_.front().pose, k % 2 == 0 ? 1.0 : 0.25);
      const double f = objective.evaluate(m, level);
      if (f > best.fitness) best = {m, f};
    }
    result.evaluations += options_.best_mutations;
    population_.front() = best;

    // 4. The other elites mutated; a mutant replaces its parent when better.
    for (std::size_t i = 1; i < n_elite; ++i) {
      const Pose2 m = mutate(population_[i].pose, 1.0);
      const double f = objective.evaluate(m, level);
      if (f > population_[i].fitness) population_[i] = {m, f};
    }
    result.evaluations += static_cast<long>(n_elite - 1);

    // 5–6. The inferior group: copies of the best, crossed with an elite and mutated, or
    // re-initialised around the prior.
    std::uniform_int_distribution<std::size_t> pick_elite(0, n_elite - 1);
    for (std::size_t i = n_elite; i < n; ++i) {
      const double r = u01(rng_);
      Pose2 child = best.pose;
      if (r < options_.reinit_fraction) {
        child = random_around_prior();
      } else if (r < options_.reinit_fraction + options_.crossover_fraction) {
        const Pose2& mate = population_[pick_elite(rng_)].pose;
        if (u01(rng_) < 0.5) {
          // Crossover I: the position of one parent with the orientation of the other.
          child = u01(rng_) < 0.5 ? Pose2{best.pose.x, best.pose.y, mate.theta}
                                  : Pose2{mate.x, mate.y, best.pose.theta};
        } else {
          // Crossover II: a random linear combination of the two parents.
          const double lambda = u01(rng_);
          child = {lambda * best.pose.x + (1.0 - lambda) * mate.x,
                   lambda * best.pose.y + (1.0 - lambda) * mate.y,
                   wrap_angle(mate.theta + lambda * wrap_angle(best.pose.theta - mate.theta))};
        }
        child = mutate(child, 1.0);
      } else {
        child = mutate(child, 1.0);
      }
      population_[i] = {child, objective.evaluate(child, level)};
    }
    result.evaluations += static_cast<long>(n - n_elite);
    std::sort(population_.begin(), population_.end(),
              [](const Individual& a, const Individual& b) { return a.fitness > b.fitness; });
    ++age_;
    ++result.generations;

    if (until_stall && level == 0) {
      const double b = population_.front().fitness;
      stall = b > last_best + options_.stall_tolerance ? 0 : stall + 1;
      last_best = std::max(last_best, b);
      // A run ends when it stalls or its budget is spent; either way, if it ends on the plateau
      // it is stuck (the robust objective's best can be below its plateau, 0, when lost).
      if (stall >= options_.stall_generations || g + 1 == budget) {
        if (b > objective.plateau() + options_.plateau_margin ||
            result.restarts >= options_.restarts) {
          break;
        }
        // Stuck on the plateau: re-initialise around the prior, keep the best.
        const Individual keep = population_.front();
        initialise(prior_);
        population_.back() = keep;
        ++result.restarts;
        stall = 0;
        last_best = -1.0;
        g = -1;  // a fresh budget of generations
      }
    }
  }
  result.b_in_a = population_.front().pose;
  result.score = objective.evaluate(result.b_in_a, 0);
  result.paper_score = objective.paper_score(result.b_in_a);
  return result;
}

void GeneticMerger::move_population(const Pose2& delta_a, const Pose2& delta_b) {
  const Pose2 inv_a = delta_a.inverse();
  for (auto& ind : population_)
    ind.pose = inv_a.compose(ind.pose).compose(delta_b);
  prior_ = inv_a.compose(prior_).compose(delta_b);
  level_ = -1;  // the fitness values are stale: the maps changed too
}

GeneticResult merge_maps(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& prior,
                         const GeneticMergerOptions& ga, const MergeObjectiveOptions& objective) {
  const MergeObjective f(a, b, objective);
  GeneticMerger merger(ga);
  merger.initialise(prior);
  return merger.run(f);
}

}  // namespace vergence::grid
