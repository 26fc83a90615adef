// Composing two maps once their relative pose is known, and pictures of the alignment.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <opencv2/core.hpp>

namespace vergence::grid {

// Largest side (cells) of a merged grid, and most cells in all (2^26: 256 MB of log-odds),
// whatever the transform. merge_grids refuses more; check_merge_extent says so before a search.
inline constexpr int kMaxMergeCells = 40000;
inline constexpr double kMaxMergedCells = 67108864.0;

// The bounding box, in A's cells, of A together with B when B's map frame lies anywhere within
// `spread_xy_m` (in x and in y) of prior's position, at any rotation: an upper bound on the size
// of merge_grids(a, b, pose) for every pose a search around `prior` can return. Computed in
// double, so that a huge resolution or a far origin gives a huge number, not an int overflow.
struct MergeExtent {
  double width_cells = 0.0;
  double height_cells = 0.0;
  bool fits() const;  // finite, each side <= kMaxMergeCells, the area <= kMaxMergedCells
};
MergeExtent merge_extent_bound(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& prior,
                               double spread_xy_m);

// Map A and map B (moved by b_in_a: p_A = R(θ) p_B + t) in one grid in A's map frame, with A's
// resolution and orientation, just large enough for both. Where both maps know a cell their
// log-odds add (independent evidence); elsewhere the one that knows it wins. Throws
// std::length_error when the merged grid would be larger than kMaxMergeCells a side or
// kMaxMergedCells in all.
OccupancyGrid merge_grids(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a);

// A colour picture of the two maps in A's frame: free space light grey, A's obstacles red, B's
// obstacles (moved by b_in_a) green, where they coincide yellow. Row 0 is the top of the map.
cv::Mat overlay_image(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a);

// The paper's Fig. 2: the overlay at `before` and at `after`, side by side.
cv::Mat overlay_before_after(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& before,
                             const Pose2& after);

}  // namespace vergence::grid
