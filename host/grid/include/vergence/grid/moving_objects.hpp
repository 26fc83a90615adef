// Moving objects (§IV). Detection by inconsistency: a scan end point that falls on space the map
// had seen free is a moving point; the scan is cut into segments at range jumps, and a segment
// with more than half moving points is a moving object. The moving-object map counts, per
// cell, how often moving points were seen there; cells at or above a threshold are dynamic.
// Cooperative fusion: another vehicle's objects are moved into the ego frame by the merge
// transform, and objects whose extents overlap are one object.
//
// detect_moving_objects is the paper's test on one scan. MovingObjectDetector adds what a
// scan-to-map test lacks on a real street, where most returns that "fall on free space" are
// not movers (docs/grid.md, "Moving objects"):
//  - a history of returns per cell: a cell that has given returns over static_after_s is
//    structure, and no return within static_margin_cells of it is moving (grazing rays clear
//    the cells beside a wall or a post, and a pose a few centimetres off puts a return there);
//  - the test on the cell as it was before its first return: an object entering free space
//    stays moving while it stands on the cells it entered, instead of being inserted once and
//    then looking static on its own trail.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <cstdint>
#include <optional>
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

  // MovingObjectDetector only (must be positive there):
  double static_after_s = 0.0;  // returns over this long make a cell static
  int static_min_hits = 3;      // ... and at least this many of them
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

// The paper's test with a history of returns per cell, on the geometry of a local map (see the
// top of this file). The history lives with the detector: one detector per local map.
class MovingObjectDetector {
 public:
  MovingObjectDetector(const OccupancyGrid& geometry, const MovingObjectOptions& options);

  // `map` is the map before the scan is inserted; `sensor_pose` is in its frame; `t_s` is the
  // scan's time (increasing from call to call).
  MovingObjectDetection detect(const LaserScan& scan, const Pose2& sensor_pose,
                               const OccupancyGrid& map, double t_s);

  // A cell that has given returns over static_after_s (and static_min_hits of them) and that
  // `map` does not now hold free (a pedestrian that stood still, then left, is no structure).
  bool is_static(int ix, int iy, const OccupancyGrid& map) const;
  const MovingObjectOptions& options() const { return options_; }

 private:
  struct Cell {
    float first_s = 0.0F;  // time of the first return of the current run of returns
    float last_s = 0.0F;
    std::uint16_t hits = 0;
    bool free_before = false;  // the map had it free just before that first return
  };
  bool static_near(const Eigen::Vector2i& c, const OccupancyGrid& map) const;

  OccupancyGrid geometry_;
  MovingObjectOptions options_;
  std::vector<Cell> cells_;
  std::optional<double> t0_;  // the first scan's time: the cells' times are after it
};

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

// The scan with the beams of moving points dropped (a range below range_min: no return, and
// nothing cleared by them), so that inserting it does not smear the movers into the static map.
// Taking them for beams without a return would clear the space behind every return wrongly
// taken for moving: a wall's interior would turn free.
LaserScan without_moving_points(const LaserScan& scan, const MovingObjectDetection& detection);

// Objects of another vehicle moved into the ego frame (`other_in_ego`: p_ego = R p_other + t).
std::vector<MovingObject> transform_objects(const std::vector<MovingObject>& objects,
                                            const Pose2& other_in_ego, std::uint32_t source_bit);

// The objects whose centroid lies off a body: outside the rectangle `size_m` (length along
// the body's heading, width) centred on `body`, grown by margin_m. A zero size keeps them all.
std::vector<MovingObject> objects_off(std::vector<MovingObject> objects, const Pose2& body,
                                      const Eigen::Vector2d& size_m, double margin_m);

// Ego and transformed-other objects fused: objects whose extents, grown by margin_m, overlap
// are the same object (extent = union, centroid weighted by points, sources or-ed).
std::vector<MovingObject> fuse_moving_objects(const std::vector<MovingObject>& ego,
                                              const std::vector<MovingObject>& other_in_ego_frame,
                                              double margin_m = 0.3);

}  // namespace vergence::grid
