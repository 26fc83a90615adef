// Composing two maps once their relative pose is known, and pictures of the alignment.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

namespace vergence::grid {

// Largest side (cells) of a merged grid, whatever the transform.
inline constexpr int kMaxMergeCells = 40000;

// Map A and map B (moved by b_in_a: p_A = R(θ) p_B + t) in one grid in A's map frame, with A's
// resolution and orientation, just large enough for both. Where both maps know a cell their
// log-odds add (independent evidence); elsewhere the one that knows it wins.
OccupancyGrid merge_grids(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a);

// A colour picture of the two maps in A's frame: free space light grey, A's obstacles red, B's
// obstacles (moved by b_in_a) green, where they coincide yellow. Row 0 is the top of the map.
cv::Mat overlay_image(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a);

// The paper's Fig. 2: the overlay at `before` and at `after`, side by side.
cv::Mat overlay_before_after(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& before,
                             const Pose2& after);

}  // namespace vergence::grid
