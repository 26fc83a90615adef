// Benchmark of the grid merging (Li & Nashashibi §III) on synthetic 400 × 400-cell maps.
//  - BM_Objective: objective evaluations per second (finest and coarsest level; paper, robust).
//  - BM_GeneticMerge / BM_FeatureMerge: one merge of a fixed pair.
//  - After the Google Benchmark runs, `--trials=N` (default 100) random trials with initial
//    errors up to ±30 m / ±30°: a quarter consistent, a quarter with moving objects, a quarter
//    with partial overlap, a quarter both; the GA and the ORB + RANSAC baseline of
//    multirobot_map_merge on each. A success is within two cells and 1° of the truth. The
//    summary goes to `--summary_out=PATH` (default bench_grid_summary.json).
//  - Then `--inconsistency_trials=N` (default 100) pairs per inconsistency level of the generator
//    (world2d.hpp inconsistency_level, 0 clean .. 3 strongest; `--inconsistency_level=L` for one),
//    the paper's objective against the robust one, prior off by ±10 m / ±30°, success within
//    0.3 m and 1°, CPU time per merge; in the summary under "inconsistency".
//    `--free_penalty=W` and `--symmetric=0|1` change the robust objective (for tuning);
//    BENCH_GRID_VERBOSE=1 prints every trial.
#include "vergence/grid/feature_merger.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/world2d.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace vergence::grid;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

const MergeCase& fixed_case() {
  static const MergeCase c = make_merge_case(2024);
  return c;
}

void BM_Objective(benchmark::State& state) {
  const MergeCase& c = fixed_case();
  // range(1): 0 the paper's objective, 1 the robust one (both maps' points).
  const MergeObjective f(
      c.a, c.b, state.range(1) == 0 ? MergeObjectiveOptions{} : MergeObjectiveOptions::robust());
  const int level = state.range(0) == 0 ? 0 : f.levels() - 1;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double sink = 0.0;
  for (auto _ : state) {
    const Pose2 p = c.truth_b_in_a.compose({u(rng), u(rng), 0.1 * u(rng)});
    sink += f.evaluate(p, level);
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations());
  state.counters["points"] = static_cast<double>(f.point_count());
}
BENCHMARK(BM_Objective)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1});

void BM_GeneticMerge(benchmark::State& state) {
  const MergeCase& c = fixed_case();
  const Pose2 prior = c.truth_b_in_a.compose({20.0, -15.0, 0.4});
  for (auto _ : state)
    benchmark::DoNotOptimize(merge_maps(c.a, c.b, prior).score);
}
BENCHMARK(BM_GeneticMerge)->Unit(benchmark::kMillisecond);

void BM_FeatureMerge(benchmark::State& state) {
  const MergeCase& c = fixed_case();
  for (auto _ : state)
    benchmark::DoNotOptimize(feature_merge(c.a, c.b).has_value());
}
BENCHMARK(BM_FeatureMerge)->Unit(benchmark::kMillisecond);

struct Outcome {
  bool success = false;
  double time_s = 0.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool close_to(const Pose2& est, const Pose2& truth, double cell_m) {
  return std::hypot(est.x - truth.x, est.y - truth.y) <= 2.0 * cell_m &&
         std::abs(wrap_angle(est.theta - truth.theta)) <= 1.0 * kDeg;
}

nlohmann::json run_trials(int trials) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> uxy(-30.0, 30.0);
  std::uniform_real_distribution<double> uth(-30.0 * kDeg, 30.0 * kDeg);
  std::vector<double> ga_t;
  std::vector<double> bl_t;
  std::vector<double> ga_cpu;
  int ga_ok = 0;
  int bl_ok = 0;
  int ga_ok_inconsistent = 0;
  int bl_ok_inconsistent = 0;
  int inconsistent = 0;
  int ga_within_1s = 0;
  nlohmann::json per_kind = nlohmann::json::object();
  const char* kinds[4] = {"consistent", "moving_objects", "partial_overlap", "partial_and_moving"};
  int kind_ok[4][2] = {};
  int kind_n[4] = {};
  int kind_paper_ok[4] = {};
  int paper_ok = 0;
  for (int t = 0; t < trials; ++t) {
    const int kind = t % 4;
    MergeCaseOptions o;
    o.movers = (kind == 1 || kind == 3) ? 8 : 0;
    o.partial_overlap = kind >= 2;
    const MergeCase c = make_merge_case(1000 + static_cast<std::uint64_t>(t), o);
    const Pose2 prior{c.truth_b_in_a.x + uxy(rng), c.truth_b_in_a.y + uxy(rng),
                      wrap_angle(c.truth_b_in_a.theta + uth(rng))};
    GeneticMergerOptions ga;
    ga.seed = 1 + static_cast<std::uint64_t>(t);
    auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const GeneticResult r = merge_maps(c.a, c.b, prior, ga);
    ga_cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    const double gt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The paper's objective on the same pair and prior (merge_maps defaults to the robust one).
    const GeneticResult rp = merge_maps(c.a, c.b, prior, ga, MergeObjectiveOptions{});
    const bool p_ok = close_to(rp.b_in_a, c.truth_b_in_a, c.a.resolution_m());
    paper_ok += p_ok ? 1 : 0;
    kind_paper_ok[kind] += p_ok ? 1 : 0;
    t0 = std::chrono::steady_clock::now();
    const auto f = feature_merge(c.a, c.b);
    const double bt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool g_ok = close_to(r.b_in_a, c.truth_b_in_a, c.a.resolution_m());
    const bool b_ok = f && close_to(f->b_in_a, c.truth_b_in_a, c.a.resolution_m());
    ga_t.push_back(gt);
    bl_t.push_back(bt);
    ga_ok += g_ok ? 1 : 0;
    bl_ok += b_ok ? 1 : 0;
    ga_within_1s += (g_ok && gt <= 1.0) ? 1 : 0;
    ++kind_n[kind];
    kind_ok[kind][0] += g_ok ? 1 : 0;
    kind_ok[kind][1] += b_ok ? 1 : 0;
    if (kind != 0) {
      ++inconsistent;
      ga_ok_inconsistent += g_ok ? 1 : 0;
      bl_ok_inconsistent += b_ok ? 1 : 0;
    }
  }
  for (int k = 0; k < 4; ++k) {
    per_kind[kinds[k]] = {
        {"trials", kind_n[k]},
        {"ga_success_rate", kind_n[k] ? 1.0 * kind_ok[k][0] / kind_n[k] : 0.0},
        {"ga_paper_objective_success_rate", kind_n[k] ? 1.0 * kind_paper_ok[k] / kind_n[k] : 0.0},
        {"baseline_success_rate", kind_n[k] ? 1.0 * kind_ok[k][1] / kind_n[k] : 0.0}};
  }
  const double n = std::max(1, trials);
  return {{"trials", trials},
          {"map_cells", "400x400"},
          {"initial_error", "uniform ±30 m, ±30°"},
          {"success_criterion", "within 2 cells and 1 deg of the truth"},
          {"ga_objective", "robust (merge_maps' default)"},
          {"ga_success_rate", ga_ok / n},
          {"ga_paper_objective_success_rate", paper_ok / n},
          {"ga_median_time_s", median(ga_t)},
          {"ga_median_cpu_time_s", median(ga_cpu)},
          {"ga_max_time_s", ga_t.empty() ? 0.0 : *std::max_element(ga_t.begin(), ga_t.end())},
          {"ga_success_within_1s_rate", ga_within_1s / n},
          {"baseline_success_rate", bl_ok / n},
          {"baseline_median_time_s", median(bl_t)},
          {"inconsistent_trials", inconsistent},
          {"ga_success_rate_inconsistent",
           inconsistent ? 1.0 * ga_ok_inconsistent / inconsistent : 0.0},
          {"baseline_success_rate_inconsistent",
           inconsistent ? 1.0 * bl_ok_inconsistent / inconsistent : 0.0},
          {"by_kind", per_kind}};
}

// Issue 19: the generator's inconsistency levels (world2d.hpp, inconsistency_level), the
// paper's objective against the robust one, from a prior off by uniform ±10 m / ±30°. A success
// is within 0.3 m and 1° of the truth. `trials` pairs per level (seeds 5000 + k), the same pairs
// and priors for both objectives.
nlohmann::json run_inconsistency_trials(int trials, double free_penalty, bool symmetric,
                                        int only_level) {
  nlohmann::json levels = nlohmann::json::array();
  for (int level = 0; level < kInconsistencyLevels; ++level) {
    if (only_level >= 0 && level != only_level) continue;
    std::mt19937_64 rng(91 + static_cast<std::uint64_t>(level));
    std::uniform_real_distribution<double> uxy(-10.0, 10.0);
    std::uniform_real_distribution<double> uth(-30.0 * kDeg, 30.0 * kDeg);
    const MergeCaseOptions o = inconsistency_level(level);
    struct Kind {
      const char* name;
      MergeObjectiveOptions options;
      std::vector<double> cpu_s;
      std::vector<double> errors_m;
      int ok = 0;
      int ok_within_1s = 0;
    };
    MergeObjectiveOptions robust = MergeObjectiveOptions::robust();
    robust.free_penalty = free_penalty;
    robust.symmetric = symmetric;
    Kind kinds[2] = {{"paper", MergeObjectiveOptions{}, {}, {}, 0, 0},
                     {"robust", robust, {}, {}, 0, 0}};
    for (int t = 0; t < trials; ++t) {
      const MergeCase c = make_merge_case(5000 + static_cast<std::uint64_t>(t), o);
      const Pose2 prior{c.truth_b_in_a.x + uxy(rng), c.truth_b_in_a.y + uxy(rng),
                        wrap_angle(c.truth_b_in_a.theta + uth(rng))};
      for (auto& k : kinds) {
        GeneticMergerOptions ga;
        ga.seed = 1 + static_cast<std::uint64_t>(t);
        const std::clock_t c0 = std::clock();
        const GeneticResult r = merge_maps(c.a, c.b, prior, ga, k.options);
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        const double dxy = std::hypot(r.b_in_a.x - c.truth_b_in_a.x, r.b_in_a.y - c.truth_b_in_a.y);
        const bool ok =
            dxy <= 0.3 && std::abs(wrap_angle(r.b_in_a.theta - c.truth_b_in_a.theta)) <= 1.0 * kDeg;
        k.cpu_s.push_back(cpu);
        k.errors_m.push_back(dxy);
        k.ok += ok ? 1 : 0;
        k.ok_within_1s += (ok && cpu <= 1.0) ? 1 : 0;
        if (std::getenv("BENCH_GRID_VERBOSE") != nullptr) {
          std::fprintf(stderr,
                       "level %d trial %d %s: error %.3f m %.3f deg score %.3f paper %.3f restarts "
                       "%d gens %d\n",
                       level, t, k.name, dxy,
                       std::abs(wrap_angle(r.b_in_a.theta - c.truth_b_in_a.theta)) / kDeg, r.score,
                       r.paper_score, r.restarts, r.generations);
        }
      }
    }
    nlohmann::json j = {{"level", level},
                        {"missing_wall_fraction", o.missing_wall_fraction},
                        {"blobs", o.blobs},
                        {"partial_overlap", o.partial_overlap},
                        {"trials", trials}};
    const double n = std::max(1, trials);
    for (const auto& k : kinds) {
      j[k.name] = {{"success_rate", k.ok / n},
                   {"success_within_1s_rate", k.ok_within_1s / n},
                   {"median_cpu_time_s", median(k.cpu_s)},
                   {"max_cpu_time_s",
                    k.cpu_s.empty() ? 0.0 : *std::max_element(k.cpu_s.begin(), k.cpu_s.end())},
                   {"median_error_m", median(k.errors_m)}};
    }
    std::fprintf(stderr, "level %d: paper %.2f robust %.2f (median cpu %.3f / %.3f s)\n", level,
                 kinds[0].ok / n, kinds[1].ok / n, median(kinds[0].cpu_s), median(kinds[1].cpu_s));
    levels.push_back(j);
  }
  return {{"initial_error", "uniform ±10 m, ±30°"},
          {"success_criterion", "within 0.3 m and 1 deg of the truth"},
          {"time", "CPU time of merge_maps on one core (objective built + GA)"},
          {"robust_free_penalty", free_penalty},
          {"robust_symmetric", symmetric},
          {"levels", levels}};
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 100;
  int inconsistency_trials = 100;
  double free_penalty = MergeObjectiveOptions::robust().free_penalty;
  bool symmetric = MergeObjectiveOptions::robust().symmetric;
  int only_level = -1;
  std::string summary = "bench_grid_summary.json";
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--trials=", 9) == 0) {
      trials = std::atoi(argv[i] + 9);
    } else if (std::strncmp(argv[i], "--inconsistency_trials=", 23) == 0) {
      inconsistency_trials = std::atoi(argv[i] + 23);
    } else if (std::strncmp(argv[i], "--inconsistency_level=", 22) == 0) {
      only_level = std::atoi(argv[i] + 22);
    } else if (std::strncmp(argv[i], "--free_penalty=", 15) == 0) {
      free_penalty = std::atof(argv[i] + 15);
    } else if (std::strncmp(argv[i], "--symmetric=", 12) == 0) {
      symmetric = std::atoi(argv[i] + 12) != 0;
    } else if (std::strncmp(argv[i], "--summary_out=", 14) == 0) {
      summary = argv[i] + 14;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  nlohmann::json j = trials > 0 ? run_trials(trials) : nlohmann::json::object();
  if (inconsistency_trials > 0) {
    j["inconsistency"] =
        run_inconsistency_trials(inconsistency_trials, free_penalty, symmetric, only_level);
  }
  if (!j.empty()) {
    std::ofstream(summary) << j.dump(2) << "\n";
    std::fprintf(stderr, "%s\n", j.dump(2).c_str());
  }
  return 0;
}
