// Moving objects (§IV). Detection by inconsistency: a scan end point that falls on space the map
// had seen free is a moving point; the scan is cut into segments at range jumps, and a segment
// with more than half moving points is a moving object. The moving-object map counts, per
// cell, how often moving points were seen there; cells at or above a threshold are dynamic.
// Cooperative fusion: another vehicle's objects are moved into the ego frame by the merge
// transform, and objects whose extents overlap are one object.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <cstdint>
#include <vector>

namespace vergence::grid {

struct MovingObject {
  Eigen::Vector2d centroid{0, 0};  // map frame
  Eigen::Vector2d min{0, 0};       // axis-aligned extent in the map frame
  Eigen::Vector2d max{0, 0};
  int points = 0;
  std::uint32_t sources = 1;  // bit mask of the vehicles that saw it (bit 0 = ego)
};

struct MovingObjectOptions {
  double free_threshold = 0.3;  // a cell below this was seen free
  double segment_gap_m = 0.6;   // consecutive points farther apart start a new segment
  int min_segment_points = 3;
  double moving_fraction = 0.5;  // a segment with more than this fraction is moving
  int map_count_threshold = 3;   // moving-object map: a cell is dynamic at this count
  // A point next to an obstacle of the map (a cell above obstacle_threshold within this many
  // cells) is not moving even on a free cell: the rays that graze a wall clear its neighbouring
  // cells, so a later hit there is the wall again, not a mover. 0: the paper's test alone.
  int static_margin_cells = 0;
  double obstacle_threshold = 0.6;
};

struct MovingObjectDetection {
  std::vector<Eigen::Vector2d> points;  // scan end points in the map frame
  std::vector<bool> moving_point;       // per point: fell on previously free space
  std::vector<MovingObject> objects;
};

// `map` is the map before the scan is inserted; `sensor_pose` is in its frame.
MovingObjectDetection detect_moving_objects(const LaserScan& scan, const Pose2& sensor_pose,
                                            const OccupancyGrid& map,
                                            const MovingObjectOptions& options = {});

// Per-cell counts of moving points, on the geometry of a local map.
class MovingObjectMap {
 public:
  MovingObjectMap(const OccupancyGrid& geometry, int count_threshold);
  void add(const MovingObjectDetection& detection);
  int count(int ix, int iy) const { return counts_[geometry_.index(ix, iy)]; }
  bool is_dynamic(int ix, int iy) const { return count(ix, iy) >= threshold_; }
  bool is_dynamic_at(const Eigen::Vector2d& p_map) const;

 private:
  OccupancyGrid geometry_;
  int threshold_;
  std::vector<int> counts_;
};

// The scan with the returns of moving points removed (set to +inf, a non-return), so that
// inserting it does not smear the movers into the static map.
LaserScan without_moving_points(const LaserScan& scan, const MovingObjectDetection& detection);

// Objects of another vehicle moved into the ego frame (`other_in_ego`: p_ego = R p_other + t).
std::vector<MovingObject> transform_objects(const std::vector<MovingObject>& objects,
                                            const Pose2& other_in_ego, std::uint32_t source_bit);

// Ego and transformed-other objects fused: objects whose extents, grown by margin_m, overlap
// are the same object (extent = union, centroid weighted by points, sources or-ed).
std::vector<MovingObject> fuse_moving_objects(const std::vector<MovingObject>& ego,
                                              const std::vector<MovingObject>& other_in_ego_frame,
                                              double margin_m = 0.3);

}  // namespace vergence::grid
