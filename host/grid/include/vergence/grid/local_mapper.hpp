// Incremental maximum-likelihood SLAM of one vehicle (§II-A): each scan is matched against the
// map built so far, starting from the odometry prediction, and then inserted at the matched pose.
// The matched poses are the "corrected odometry" that drives the GPS EKF (§II-B).
#pragma once

#include "vergence/grid/occupancy_grid.hpp"
#include "vergence/grid/scan_matcher.hpp"

namespace vergence::grid {

struct LocalMapperOptions {
  int width_cells = 400;
  int height_cells = 400;
  double resolution_m = 0.25;
  // The map frame is the vehicle's start pose; the grid is centred on it.
  InverseSensorModel sensor_model{};
  ScanMatcherOptions matcher{};
  Pose2 sensor_in_vehicle{};     // laser mounting
  int min_points_to_match = 20;  // fewer returns: trust the odometry alone
};

class LocalMapper {
 public:
  explicit LocalMapper(LocalMapperOptions options = {});

  // One step: predict the pose with the odometry increment (in the previous vehicle frame),
  // match the scan against the map, insert it; returns the corrected pose in the map frame.
  Pose2 add_scan(const LaserScan& scan, const Pose2& odometry_increment);

  // The two halves of add_scan, for callers that look at the scan between them (moving objects).
  MatchResult match(const LaserScan& scan, const Pose2& predicted) const;
  void insert(const LaserScan& scan, const Pose2& pose);

  const OccupancyGrid& map() const { return map_; }
  const Pose2& pose() const { return pose_; }
  // The corrected odometry increment of the last step (previous pose to the current one).
  const Pose2& corrected_increment() const { return corrected_increment_; }
  int scans_inserted() const { return scans_; }
  const LocalMapperOptions& options() const { return options_; }

 private:
  LocalMapperOptions options_;
  OccupancyGrid map_;
  ScanMatcher matcher_;
  Pose2 pose_{};
  Pose2 corrected_increment_{};
  int scans_ = 0;
};

}  // namespace vergence::grid
