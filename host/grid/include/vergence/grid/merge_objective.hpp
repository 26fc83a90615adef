// The map-merging objective of §III: for a candidate pose of map B's frame in map A's frame
// (p_A = R(θ) p_B + (x, y)), the occupancy of map A at the transformed positions of map B's
// local-maximum occupied cells, summed (the paper) or averaged (`evaluate`, in [0, 1]). Cells of
// B that land on A's free or unknown space add little, so the parts of the maps that disagree
// (moving objects, sensor differences, areas only one vehicle saw) are ignored rather than
// penalised.
//
// Levels: level 0 is A's occupancy itself. Coarser levels (used by the genetic algorithm to find
// the basin from ±30 m / ±30°, see docs/grid.md) take at each cell the largest occupancy within
// a radius and smooth it, i.e. the best occupancy reachable within that tolerance.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace vergence::grid {

struct MergeObjectiveOptions {
  double occupied_threshold = 0.6;  // B cells above this (and local maxima) are the points
  double unknown_value = 0.5;       // A's occupancy taken for its unknown cells and outside it
  // The same at the coarse levels only: lower, so that the flat unknown plateau (B moved off A)
  // does not out-score a near miss while the GA is still looking for the basin.
  double coarse_unknown_value = 0.2;
  std::vector<int> level_radii_cells = {8, 4, 2};  // coarser levels, coarsest first
  int coarse_max_points = 600;  // points used at coarse levels (evenly sub-sampled)
};

// The centres (map frame) of the cells above `threshold` that are >= their 8 neighbours.
std::vector<Eigen::Vector2d> local_maximum_cells(const OccupancyGrid& grid, double threshold);

class MergeObjective {
 public:
  MergeObjective(const OccupancyGrid& a, const OccupancyGrid& b,
                 MergeObjectiveOptions options = {});

  // Number of levels; level 0 is the paper's objective, level levels()-1 the coarsest.
  int levels() const { return static_cast<int>(fields_.size()); }
  // Mean occupancy of A at B's points moved by `b_in_a`, at `level`.
  double evaluate(const Pose2& b_in_a, int level = 0) const;
  // The paper's sum at level 0.
  double sum(const Pose2& b_in_a) const;
  std::size_t point_count() const { return points_.size(); }
  // The score of B lying wholly on A's unknown space or beyond A (level 0).
  double plateau() const { return options_.unknown_value; }
  const std::vector<Eigen::Vector2d>& points_b() const { return points_; }

 private:
  double sum_points(const Pose2& b_in_a, int level, const std::vector<Eigen::Vector2d>& pts) const;

  MergeObjectiveOptions options_;
  Pose2 a_origin_inv_;
  double a_inv_res_ = 1.0;
  std::vector<cv::Mat> fields_;  // CV_32F occupancy of A per level (0 = finest)
  std::vector<double> outside_;  // value beyond A per level
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> coarse_points_;
};

}  // namespace vergence::grid
