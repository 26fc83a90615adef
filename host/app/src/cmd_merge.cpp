// vergence merge A.yaml B.yaml [--init X,Y,THETA] [--out merged.yaml] [--json]
// Aligns map B to map A with the genetic algorithm of Li & Nashashibi (§III) and prints the pose
// of B's map frame in A's map frame (p_A = R(theta) p_B + (x, y)), the score and the time.
#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/map_io.hpp"
#include "vergence/grid/map_merge.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using vergence::app::CommandError;
namespace grid = vergence::grid;

struct MergeArgs {
  std::string map_a;
  std::string map_b;
  std::string init;
  std::string out;
  std::string overlay;
  bool json = false;
  std::uint64_t seed = 1;
  std::string objective = "robust";  // or "paper" (Li & Nashashibi's score)
};

grid::Pose2 parse_init(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CommandError{"--init: '" + item +
                         "' is not a number (expected X,Y,THETA in m, m, rad)"};
    }
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    throw CommandError{"--init expects three finite numbers X,Y,THETA (m, m, rad), got '" + text +
                       "'"};
  }
  return {v[0], v[1], v[2]};
}

grid::OccupancyGrid load(const std::string& path) {
  try {
    return grid::load_map(path);
  } catch (const grid::MapFileError& e) {
    throw vergence::app::usage_error(e.what());
  }
}

// Before the search: the merged map of any pose the search can return must fit, so that a huge
// resolution or a far origin is refused in a second, naming the files, not after the search.
void check_merge_fits(const MergeArgs& args, const grid::OccupancyGrid& a,
                      const grid::OccupancyGrid& b, const grid::Pose2& prior, double spread_m) {
  const grid::MergeExtent e = grid::merge_extent_bound(a, b, prior, spread_m);
  if (e.fits()) return;
  char size[64];
  std::snprintf(size, sizeof size, "%.3g x %.3g", e.width_cells, e.height_cells);
  char a_res[32];
  char b_res[32];
  std::snprintf(a_res, sizeof a_res, "%.3g", a.resolution_m());
  std::snprintf(b_res, sizeof b_res, "%.3g", b.resolution_m());
  throw vergence::app::usage_error(
      args.map_a + " and " + args.map_b + ": the merged map could be " + size + " cells of " +
      a_res + " m (at most " + std::to_string(grid::kMaxMergeCells) + " a side, " +
      std::to_string(static_cast<long long>(grid::kMaxMergedCells)) +
      " in all): check both files' resolution (A " + a_res + " m, B " + b_res +
      " m) and origin, and --init");
}

void run_merge(const MergeArgs& args) {
  const grid::OccupancyGrid a = load(args.map_a);
  const grid::OccupancyGrid b = load(args.map_b);
  const grid::Pose2 prior = args.init.empty() ? grid::Pose2{} : parse_init(args.init);
  grid::GeneticMergerOptions ga;
  ga.seed = args.seed;
  check_merge_fits(args, a, b, prior, ga.init_spread_xy_m);
  const auto t0 = std::chrono::steady_clock::now();
  const grid::MergeObjective objective(a, b,
                                       args.objective == "paper"
                                           ? grid::MergeObjectiveOptions{}
                                           : grid::MergeObjectiveOptions::robust());
  if (objective.point_count() == 0) {
    throw CommandError{args.map_b + ": no occupied cells above 0.6 to align"};
  }
  grid::GeneticMerger merger(ga);
  merger.initialise(prior);
  const grid::GeneticResult r = merger.run(objective);
  const double time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (args.json) {
    const nlohmann::json j = {{"x", r.b_in_a.x},
                              {"y", r.b_in_a.y},
                              {"theta", r.b_in_a.theta},
                              {"score", r.score},
                              {"objective", args.objective},
                              {"paper_score", r.paper_score},
                              {"time_s", time_s},
                              {"generations", r.generations},
                              {"evaluations", r.evaluations}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("pose of B in A: x = %.3f m, y = %.3f m, theta = %.4f rad (%.2f deg)\n", r.b_in_a.x,
                r.b_in_a.y, r.b_in_a.theta, r.b_in_a.theta * 180.0 / 3.141592653589793);
    std::printf(
        "score %.4f (%s objective), the paper's %.4f (mean occupancy of A at B's %zu occupied "
        "cells), %d generations, %.3f s\n",
        r.score, args.objective.c_str(), r.paper_score, objective.point_count(), r.generations,
        time_s);
  }
  if (!args.out.empty()) {
    try {
      grid::save_map(grid::merge_grids(a, b, r.b_in_a), args.out);
    } catch (const grid::MapFileError& e) {
      throw CommandError{e.what()};
    } catch (const std::length_error& e) {
      throw vergence::app::job_error(args.out + ": " + e.what());
    }
  }
  std::string overlay = args.overlay;
  if (overlay.empty() && !args.out.empty()) {
    std::filesystem::path p(args.out);
    overlay = (p.parent_path() / (p.stem().string() + "_overlay.png")).string();
  }
  if (!overlay.empty() &&
      !cv::imwrite(overlay, grid::overlay_before_after(a, b, prior, r.b_in_a))) {
    throw CommandError{overlay + ": cannot write the overlay PNG"};
  }
}

const vergence::app::CommandRegistration reg{
    "merge", [](CLI::App& top) {
      auto args = std::make_shared<MergeArgs>();
      auto* c = top.add_subcommand(
          "merge",
          "Merge two map_server maps (Li & Nashashibi's genetic algorithm): prints the pose of map "
          "B's frame in map A's frame, p_A = R(theta) p_B + (x, y)");
      c->add_option("A", args->map_a, "map A (map_server YAML)")
          ->required()
          ->check(CLI::ExistingFile);
      c->add_option("B", args->map_b, "map B (map_server YAML)")
          ->required()
          ->check(CLI::ExistingFile);
      c->add_option("--init", args->init,
                    "prior pose of B in A, X,Y,THETA (m, m, rad), e.g. from GPS; searched ±30 m, "
                    "±30° around it (default 0,0,0)");
      c->add_option(
          "--out", args->out,
          "write the merged map here (map_server YAML + PGM) and the before/after overlay "
          "as <name>_overlay.png beside it");
      c->add_option("--overlay", args->overlay, "write the before/after overlay PNG here");
      c->add_option("--seed", args->seed, "random seed of the genetic algorithm")
          ->capture_default_str()
          ->check(vergence::app::unsigned_integer());
      c->add_option("--objective", args->objective,
                    "robust: unknown space is no evidence and B's walls on A's free space cost, "
                    "for maps that disagree (docs/grid.md); paper: Li & Nashashibi's mean "
                    "occupancy")
          ->capture_default_str()
          ->check(CLI::IsMember({"robust", "paper"}));
      c->add_flag(
          "--json", args->json,
          "print one JSON object {x, y, theta, score, objective, paper_score, time_s, ...}");
      c->callback([args] { run_merge(*args); });
    }};

}  // namespace
