// Grid-based maximum-likelihood scan matching (§II-A): the pose of a scan is
//   x* = argmax_x  P(z | x, M) · P(x | x̂, u),
// with P(z | x, M) a likelihood field of the map so far (Thrun et al., Probabilistic Robotics
// §6.4: each end point scored by its distance to the nearest occupied cell) and P(x | x̂, u) a
// Gaussian around the odometry prediction x̂. The argmax is found by an exhaustive correlative
// search over a window around x̂, then refined on finer steps (Olson, "Real-time correlative
// scan matching", ICRA 2009).
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace vergence::grid {

struct ScanMatcherOptions {
  double occupied_threshold = 0.6;  // cells above this are obstacles of the likelihood field
  double hit_sigma_m = 0.1;         // σ of an end point around the nearest obstacle
  double random_weight = 0.05;      // z_rand: floor of a point's likelihood (outliers, movers)
  double window_xy_m = 0.5;         // search ± this around the prediction
  double window_theta_rad = 0.1;    // and ± this in heading
  double step_theta_rad = 0.01;     // coarse heading step (xy step = one cell)
  int refinements = 2;              // each halves the steps around the best pose
  double prior_sigma_xy_m = 0.3;    // σ of P(x | x̂, u) in position
  double prior_sigma_theta_rad = 0.1;
  int max_points = 400;  // scan points used (evenly sub-sampled)
  // > 0: the field is flat beyond this many hit σ from an obstacle (the likelihood there is
  // z_rand's floor to within e^(−n²/2)), so that update_map() recomputes it only around what
  // changed — on a large map the whole field's distance transform per scan costs far more than
  // the match. 0: the exact field, rebuilt whole by update_map() too.
  double saturation_sigmas = 0.0;
};

struct MatchResult {
  Pose2 pose;
  double log_likelihood = 0.0;  // log P(z | x, M), summed over the points used
  double log_posterior = 0.0;   // plus log P(x | x̂, u)
  int points_used = 0;
};

class ScanMatcher {
 public:
  explicit ScanMatcher(ScanMatcherOptions options = {}) : options_(options) {}

  // Rebuilds the likelihood field from the map (call after the map has changed).
  void set_map(const OccupancyGrid& map);
  // The same after a change confined to `changed` (cells of the map): only the field within
  // the saturation distance of it is recomputed. The same field as set_map()'s.
  void update_map(const OccupancyGrid& map, const cv::Rect& changed);
  bool has_map() const { return !field_.empty(); }

  // Matches `points` (sensor frame) taken from the vehicle at `predicted` (map frame), with the
  // sensor mounted at `sensor_in_vehicle`.
  MatchResult match(const std::vector<Eigen::Vector2d>& points, const Pose2& predicted,
                    const Pose2& sensor_in_vehicle = {}) const;

  // log P(z | x, M) of the points seen from vehicle pose `pose`.
  double log_likelihood(const std::vector<Eigen::Vector2d>& points, const Pose2& pose,
                        const Pose2& sensor_in_vehicle = {}) const;

  const ScanMatcherOptions& options() const { return options_; }

 private:
  double score_rotated(const std::vector<Eigen::Vector2d>& rotated, double tx, double ty) const;
  // The field of the cells of `region` from the obstacles of `crop` (which holds it).
  void compute_field(const OccupancyGrid& map, const cv::Rect& region, const cv::Rect& crop);
  int saturation_cells(double resolution_m) const;

  ScanMatcherOptions options_;
  OccupancyGrid geometry_;  // only the geometry of the map (size, resolution, origin)
  cv::Mat field_;           // CV_32F, log-likelihood of an end point in each cell
  float outside_log_ = 0.0F;
};

}  // namespace vergence::grid
