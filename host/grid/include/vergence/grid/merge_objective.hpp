// The map-merging objective of §III: for a candidate pose of map B's frame in map A's frame
// (p_A = R(θ) p_B + (x, y)), the occupancy of map A at the transformed positions of map B's
// local-maximum occupied cells, summed (the paper) or averaged (`evaluate`, in [0, 1]). Cells of
// B that land on A's free or unknown space add little, so the parts of the maps that disagree
// (moving objects, sensor differences, areas only one vehicle saw) are ignored rather than
// penalised.
//
// Two kinds (MergeObjectiveOptions::kind, docs/grid.md "A merge that survives inconsistent
// maps"):
//  - paper: the above; unknown space counts `unknown_value` (half evidence);
//  - robust: unknown space (and beyond the map) is no evidence (0); a point on an occupied cell
//    scores its occupied evidence 2p - 1, a point on free space is penalised by
//    free_penalty · (1 - 2p) (free only where its 3 × 3 neighbourhood is free, so a point beside
//    a thin wall is not punished); the sum is divided by the number of all points, so a pose
//    moving B off A (all on unknown) scores 0 and is never rewarded over a partial alignment.
//    With `symmetric`, A's local maxima are scored on B as well (the inverse pose) and the two
//    means averaged, so walls missing in one map cost the same whichever map it is.
//
// Levels: level 0 is A's occupancy itself. Coarser levels (used by the genetic algorithm to find
// the basin from ±30 m / ±30°, see docs/grid.md) take at each cell the largest occupancy within
// a radius and smooth it, i.e. the best occupancy reachable within that tolerance.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace vergence::grid {

enum class MergeObjectiveKind { paper, robust };

struct MergeObjectiveOptions {
  // Default paper: every MergeObjective built with the default options (the coop vehicle, the
  // CLI) keeps the paper's numbers; merge_maps defaults to robust().
  MergeObjectiveKind kind = MergeObjectiveKind::paper;
  double occupied_threshold = 0.6;  // B cells above this (and local maxima) are the points
  double unknown_value = 0.5;       // A's occupancy taken for its unknown cells and outside it
  // The same at the coarse levels only: lower, so that the flat unknown plateau (B moved off A)
  // does not out-score a near miss while the GA is still looking for the basin.
  double coarse_unknown_value = 0.2;
  std::vector<int> level_radii_cells = {8, 4, 2};  // coarser levels, coarsest first
  int coarse_max_points = 600;  // points used at coarse levels (evenly sub-sampled)
  // Robust kind only (unknown_value and coarse_unknown_value are not used by it).
  double free_penalty = 0.5;  // weight of a point on free space against one on occupied
  bool symmetric = true;      // also A's points on B

  static MergeObjectiveOptions robust() {
    MergeObjectiveOptions o;
    o.kind = MergeObjectiveKind::robust;
    return o;
  }
};

// The centres (map frame) of the cells above `threshold` that are >= their 8 neighbours.
std::vector<Eigen::Vector2d> local_maximum_cells(const OccupancyGrid& grid, double threshold);

class MergeObjective {
 public:
  MergeObjective(const OccupancyGrid& a, const OccupancyGrid& b,
                 MergeObjectiveOptions options = {});

  // Number of levels; level 0 is the paper's objective, level levels()-1 the coarsest.
  int levels() const { return static_cast<int>(paper_.fields.size()); }
  MergeObjectiveKind kind() const { return options_.kind; }
  // The objective of options.kind at `level`: paper, mean occupancy of A at B's points moved by
  // `b_in_a`; robust, the score described above (in [-free_penalty, 1]).
  double evaluate(const Pose2& b_in_a, int level = 0) const;
  // The paper's sum at level 0 (whatever the kind), and its mean.
  double sum(const Pose2& b_in_a) const;
  double paper_score(const Pose2& b_in_a) const;
  std::size_t point_count() const { return points_.size(); }
  // The score of B lying wholly on A's unknown space or beyond A (level 0): unknown_value for the
  // paper's kind, 0 for the robust one.
  double plateau() const {
    return options_.kind == MergeObjectiveKind::paper ? options_.unknown_value : 0.0;
  }
  const std::vector<Eigen::Vector2d>& points_b() const { return points_; }

 private:
  // The field of one map seen from the other: its origin inverse and cell size.
  struct Target {
    Pose2 origin_inv;
    double inv_res = 1.0;
    std::vector<cv::Mat> fields;  // CV_32F per level (0 = finest)
    std::vector<double> outside;  // value beyond the map per level
  };
  static double sum_points(const Target& target, const Pose2& pts_in_map, int level,
                           const std::vector<Eigen::Vector2d>& pts);
  void build_paper(const OccupancyGrid& a);
  static Target build_robust(const OccupancyGrid& m, const MergeObjectiveOptions& o);

  MergeObjectiveOptions options_;
  Target paper_;     // A's occupancy (the paper's), always built: sum() and paper_score()
  Target robust_;    // A's evidence (robust kind)
  Target robust_b_;  // B's evidence (robust, symmetric)
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> coarse_points_;
  std::vector<Eigen::Vector2d> points_a_;  // A's local maxima (robust, symmetric)
  std::vector<Eigen::Vector2d> coarse_points_a_;
};

}  // namespace vergence::grid
