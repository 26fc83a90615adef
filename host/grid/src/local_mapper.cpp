#include "vergence/grid/local_mapper.hpp"

namespace vergence::grid {

LocalMapper::LocalMapper(LocalMapperOptions options)
    : options_(options),
      map_(options.width_cells, options.height_cells, options.resolution_m,
           Pose2{-0.5 * options.width_cells * options.resolution_m,
                 -0.5 * options.height_cells * options.resolution_m, 0.0}),
      matcher_(options.matcher) {}

MatchResult LocalMapper::match(const LaserScan& scan, const Pose2& predicted) const {
  const auto points = scan.points();
  if (scans_ == 0 || static_cast<int>(points.size()) < options_.min_points_to_match) {
    return MatchResult{predicted, 0.0, 0.0, 0};
  }
  return matcher_.match(points, predicted, options_.sensor_in_vehicle);
}

void LocalMapper::insert(const LaserScan& scan, const Pose2& pose) {
  map_.insert_scan(scan, pose.compose(options_.sensor_in_vehicle), options_.sensor_model);
  matcher_.set_map(map_);
  ++scans_;
}

Pose2 LocalMapper::add_scan(const LaserScan& scan, const Pose2& odometry_increment) {
  const Pose2 predicted = pose_.compose(odometry_increment);
  const Pose2 matched = match(scan, predicted).pose;
  corrected_increment_ = pose_.between(matched);
  pose_ = matched;
  insert(scan, pose_);
  return pose_;
}

}  // namespace vergence::grid
