#include "vergence/grid/local_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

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
  const Pose2 sensor = pose.compose(options_.sensor_in_vehicle);
  if (!(options_.matcher.saturation_sigmas > 0.0)) {
    map_.insert_scan(scan, sensor, options_.sensor_model);
    matcher_.set_map(map_);
    ++scans_;
    return;
  }
  // The likelihood field depends on which cells are obstacles only: it changes only around the
  // cells the scan turned into obstacles or out of them. Those lie within the scan's reach; the
  // obstacles there are compared before and after (on the log-odds: no exp per cell).
  const double r = (scan.range_max_m + map_.resolution_m()) / map_.resolution_m();
  const Eigen::Vector2d c = map_.map_to_grid(sensor.translation());  // cells
  const cv::Rect reach =
      cv::Rect{static_cast<int>(std::floor(c.x() - r)), static_cast<int>(std::floor(c.y() - r)),
               static_cast<int>(std::ceil(2.0 * r)) + 2, static_cast<int>(std::ceil(2.0 * r)) + 2} &
      cv::Rect{0, 0, map_.width(), map_.height()};
  const auto threshold = static_cast<float>(log_odds_of(options_.matcher.occupied_threshold));
  std::vector<std::uint8_t> before(static_cast<std::size_t>(reach.area()));
  for (int y = 0; y < reach.height; ++y)
    for (int x = 0; x < reach.width; ++x)
      before[static_cast<std::size_t>(y * reach.width + x)] =
          map_.log_odds(reach.x + x, reach.y + y) > threshold ? 1 : 0;
  map_.insert_scan(scan, sensor, options_.sensor_model);
  int x0 = reach.x + reach.width, y0 = reach.y + reach.height, x1 = -1, y1 = -1;
  for (int y = 0; y < reach.height; ++y)
    for (int x = 0; x < reach.width; ++x) {
      const std::uint8_t now = map_.log_odds(reach.x + x, reach.y + y) > threshold ? 1 : 0;
      if (now == before[static_cast<std::size_t>(y * reach.width + x)]) continue;
      x0 = std::min(x0, reach.x + x);
      y0 = std::min(y0, reach.y + y);
      x1 = std::max(x1, reach.x + x);
      y1 = std::max(y1, reach.y + y);
    }
  if (!matcher_.has_map()) {
    matcher_.set_map(map_);
  } else if (x1 >= 0) {
    matcher_.update_map(map_, cv::Rect{x0, y0, x1 - x0 + 1, y1 - y0 + 1});
  }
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
