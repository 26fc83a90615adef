#include "vergence/grid/scan_matcher.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vergence::grid {

int ScanMatcher::saturation_cells(double resolution_m) const {
  if (!(options_.saturation_sigmas > 0.0)) return std::numeric_limits<int>::max();
  return static_cast<int>(
      std::ceil(options_.saturation_sigmas * options_.hit_sigma_m / resolution_m));
}

void ScanMatcher::compute_field(const OccupancyGrid& map, const cv::Rect& region,
                                const cv::Rect& crop) {
  // Distance (in cells) of every cell to the nearest obstacle: distanceTransform measures the
  // distance to the nearest zero pixel, so obstacles are 0.
  cv::Mat free_mask(crop.height, crop.width, CV_8U);
  for (int iy = 0; iy < crop.height; ++iy) {
    auto* row = free_mask.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < crop.width; ++ix)
      row[ix] = map.probability(crop.x + ix, crop.y + iy) > options_.occupied_threshold ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double k = -0.5 * std::pow(map.resolution_m() / options_.hit_sigma_m, 2.0);
  const double flat = static_cast<double>(saturation_cells(map.resolution_m()));
  for (int iy = region.y; iy < region.y + region.height; ++iy) {
    const float* d = dist.ptr<float>(iy - crop.y);
    float* f = field_.ptr<float>(iy);
    for (int ix = region.x; ix < region.x + region.width; ++ix) {
      const double dd = std::min(static_cast<double>(d[ix - crop.x]), flat);
      f[ix] = static_cast<float>(std::log((1.0 - options_.random_weight) * std::exp(k * dd * dd) +
                                          options_.random_weight));
    }
  }
}

void ScanMatcher::set_map(const OccupancyGrid& map) {
  geometry_ = OccupancyGrid(map.width(), map.height(), map.resolution_m(), map.origin());
  field_.create(map.height(), map.width(), CV_32F);
  const cv::Rect all{0, 0, map.width(), map.height()};
  compute_field(map, all, all);
  outside_log_ = static_cast<float>(std::log(options_.random_weight));
}

void ScanMatcher::update_map(const OccupancyGrid& map, const cv::Rect& changed) {
  const int reach = saturation_cells(map.resolution_m());
  if (field_.empty() || reach == std::numeric_limits<int>::max() || field_.cols != map.width() ||
      field_.rows != map.height()) {
    set_map(map);
    return;
  }
  // A changed cell moves the field up to `reach` cells away; the field there depends on the
  // obstacles up to `reach` farther.
  const cv::Rect all{0, 0, map.width(), map.height()};
  const auto grown = [&all](const cv::Rect& r, int by) {
    return cv::Rect{r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by} & all;
  };
  const cv::Rect region = grown(changed & all, reach);
  if (region.empty()) return;
  compute_field(map, region, grown(region, reach));
}

double ScanMatcher::score_rotated(const std::vector<Eigen::Vector2d>& rotated, double tx,
                                  double ty) const {
  // `rotated` are grid coordinates (cells) of the points, rotated but not translated.
  double sum = 0.0;
  const int w = field_.cols;
  const int h = field_.rows;
  for (const auto& g : rotated) {
    const double gx = g.x() + tx;
    const double gy = g.y() + ty;
    if (gx >= 0.0 && gy >= 0.0 && gx < w && gy < h) {
      sum += static_cast<double>(field_.at<float>(static_cast<int>(gy), static_cast<int>(gx)));
    } else {
      sum += static_cast<double>(outside_log_);
    }
  }
  return sum;
}

double ScanMatcher::log_likelihood(const std::vector<Eigen::Vector2d>& points, const Pose2& pose,
                                   const Pose2& sensor_in_vehicle) const {
  std::vector<Eigen::Vector2d> g;
  g.reserve(points.size());
  const Pose2 to_grid = geometry_.origin().inverse().compose(pose.compose(sensor_in_vehicle));
  const double inv_res = 1.0 / geometry_.resolution_m();
  for (const auto& p : points)
    g.push_back(to_grid.apply(p) * inv_res);
  return score_rotated(g, 0.0, 0.0);
}

MatchResult ScanMatcher::match(const std::vector<Eigen::Vector2d>& all_points,
                               const Pose2& predicted, const Pose2& sensor_in_vehicle) const {
  MatchResult best{predicted, 0.0, -std::numeric_limits<double>::infinity(), 0};
  if (!has_map() || all_points.empty()) return best;
  // Evenly sub-sample the points.
  std::vector<Eigen::Vector2d> points;
  const std::size_t stride =
      std::max<std::size_t>(1, all_points.size() / static_cast<std::size_t>(options_.max_points));
  for (std::size_t i = 0; i < all_points.size(); i += stride)
    points.push_back(all_points[i]);
  best.points_used = static_cast<int>(points.size());

  const double res = geometry_.resolution_m();
  const double inv_res = 1.0 / res;
  const Pose2 grid_from_map = geometry_.origin().inverse();
  const double inv_var_xy = 1.0 / (options_.prior_sigma_xy_m * options_.prior_sigma_xy_m);
  const double inv_var_th = 1.0 / (options_.prior_sigma_theta_rad * options_.prior_sigma_theta_rad);

  double step_xy = res;
  double step_th = options_.step_theta_rad;
  double win_xy = options_.window_xy_m;
  double win_th = options_.window_theta_rad;
  Pose2 centre = predicted;
  std::vector<Eigen::Vector2d> rotated(points.size());
  for (int level = 0; level <= options_.refinements; ++level) {
    const int n_xy = static_cast<int>(std::ceil(win_xy / step_xy));
    const int n_th = static_cast<int>(std::ceil(win_th / step_th));
    Pose2 level_best = centre;
    double level_best_score = -std::numeric_limits<double>::infinity();
    for (int it = -n_th; it <= n_th; ++it) {
      const double th = centre.theta + it * step_th;
      // The points in grid cells for vehicle pose (0, 0, th); translation is added per candidate.
      const Pose2 rot = grid_from_map.compose(Pose2{0.0, 0.0, th}.compose(sensor_in_vehicle));
      for (std::size_t i = 0; i < points.size(); ++i)
        rotated[i] = rot.apply(points[i]) * inv_res;
      const double dth = wrap_angle(th - predicted.theta);
      for (int iy = -n_xy; iy <= n_xy; ++iy) {
        for (int ix = -n_xy; ix <= n_xy; ++ix) {
          const double x = centre.x + ix * step_xy;
          const double y = centre.y + iy * step_xy;
          // Translation of the map-frame position into grid cells (rotation part of the origin).
          const Eigen::Vector2d t =
              (grid_from_map.apply({x, y}) - grid_from_map.apply({0.0, 0.0})) * inv_res;
          const double ll = score_rotated(rotated, t.x(), t.y());
          const double dx = x - predicted.x;
          const double dy = y - predicted.y;
          const double lp = -0.5 * ((dx * dx + dy * dy) * inv_var_xy + dth * dth * inv_var_th);
          if (ll + lp > level_best_score) {
            level_best_score = ll + lp;
            level_best = {x, y, wrap_angle(th)};
            best.log_likelihood = ll;
          }
        }
      }
    }
    centre = level_best;
    best.pose = level_best;
    best.log_posterior = level_best_score;
    win_xy = step_xy;
    win_th = step_th;
    step_xy *= 0.5;
    step_th *= 0.5;
  }
  return best;
}

}  // namespace vergence::grid
