// The feature-based baseline that ROS multirobot_map_merge (hrnr/m-explore, combine_grids)
// uses: ORB features on the grid images, descriptor matching, and a RANSAC similarity
// (cv::estimateAffinePartial2D); its scale is dropped to give a rigid pose. Used by the
// benchmark to compare with the genetic algorithm.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

#include <optional>

namespace vergence::grid {

struct FeatureMergerOptions {
  int orb_features = 1500;
  double ratio_test = 0.8;  // Lowe's ratio on the two best Hamming distances
  double ransac_threshold_px = 3.0;
  int min_inliers = 12;         // fewer: no estimate (m-explore's confidence check)
  double min_confidence = 0.3;  // m-explore: inliers / (8 + 0.3 matches) >= this
};

struct FeatureMergeResult {
  Pose2 b_in_a;
  int matches = 0;
  int inliers = 0;
  double scale = 1.0;
};

// A grid as the 8-bit image the features are computed on: occupied 0, free 255, unknown 128.
cv::Mat grid_to_feature_image(const OccupancyGrid& grid);

std::optional<FeatureMergeResult> feature_merge(const OccupancyGrid& a, const OccupancyGrid& b,
                                                const FeatureMergerOptions& options = {});

}  // namespace vergence::grid
