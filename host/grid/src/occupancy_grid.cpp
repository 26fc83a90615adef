#include "vergence/grid/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vergence::grid {

bool LaserScan::is_return(std::size_t i) const {
  const auto r = static_cast<double>(ranges_m[i]);
  return std::isfinite(r) && r >= range_min_m && r < range_max_m;
}

std::vector<Eigen::Vector2d> LaserScan::points() const {
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(ranges_m.size());
  for (std::size_t i = 0; i < ranges_m.size(); ++i) {
    if (!is_return(i)) continue;
    const double a = beam_angle_rad(i);
    const auto r = static_cast<double>(ranges_m[i]);
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return pts;
}

OccupancyGrid::OccupancyGrid(int width, int height, double resolution_m, Pose2 origin)
    : width_(width), height_(height), resolution_m_(resolution_m), origin_(origin) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OccupancyGrid: width and height must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("OccupancyGrid: resolution must be a positive number of metres");
  }
  cells_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0F);
}

Eigen::Vector2d OccupancyGrid::map_to_grid(const Eigen::Vector2d& p_map) const {
  return origin_.inverse().apply(p_map) / resolution_m_;
}

Eigen::Vector2d OccupancyGrid::grid_to_map(const Eigen::Vector2d& g) const {
  return origin_.apply(g * resolution_m_);
}

std::optional<Eigen::Vector2i> OccupancyGrid::cell_of(const Eigen::Vector2d& p_map) const {
  const Eigen::Vector2d g = map_to_grid(p_map);
  const double fx = std::floor(g.x());
  const double fy = std::floor(g.y());
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return std::nullopt;
  return Eigen::Vector2i{static_cast<int>(fx), static_cast<int>(fy)};
}

void OccupancyGrid::set_probability(int ix, int iy, double p, double max_log_odds) {
  p = std::clamp(p, 0.0, 1.0);
  double l = p <= 0.0 ? -max_log_odds : (p >= 1.0 ? max_log_odds : log_odds_of(p));
  l = std::clamp(l, -max_log_odds, max_log_odds);
  set_log_odds(ix, iy, static_cast<float>(l));
}

double OccupancyGrid::probability_at(const Eigen::Vector2d& p_map, double outside) const {
  const auto c = cell_of(p_map);
  return c ? probability(c->x(), c->y()) : outside;
}

void OccupancyGrid::add_log_odds(int ix, int iy, double delta, double max_log_odds) {
  float& l = cells_[index(ix, iy)];
  l = static_cast<float>(std::clamp(static_cast<double>(l) + delta, -max_log_odds, max_log_odds));
  // A cell that was observed never reads as exactly unknown again.
  if (l == 0.0F) l = delta > 0.0 ? 1e-6F : -1e-6F;
}

// Amanatides & Woo voxel traversal in grid coordinates: every cell the segment crosses, in order.
void OccupancyGrid::insert_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit,
                               const InverseSensorModel& model) {
  const double l_miss = log_odds_of(model.prob_miss);
  const double l_hit = log_odds_of(model.prob_hit);
  const Eigen::Vector2d g0 = map_to_grid(from);
  const Eigen::Vector2d g1 = map_to_grid(to);
  if (!g0.allFinite() || !g1.allFinite()) return;
  int ix = static_cast<int>(std::floor(g0.x()));
  int iy = static_cast<int>(std::floor(g0.y()));
  const int ex = static_cast<int>(std::floor(g1.x()));
  const int ey = static_cast<int>(std::floor(g1.y()));
  const Eigen::Vector2d d = g1 - g0;
  const int step_x = d.x() > 0 ? 1 : -1;
  const int step_y = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double t_dx = d.x() != 0.0 ? std::abs(1.0 / d.x()) : inf;
  const double t_dy = d.y() != 0.0 ? std::abs(1.0 / d.y()) : inf;
  double t_mx = d.x() != 0.0 ? (d.x() > 0 ? (ix + 1 - g0.x()) : (g0.x() - ix)) * t_dx : inf;
  double t_my = d.y() != 0.0 ? (d.y() > 0 ? (iy + 1 - g0.y()) : (g0.y() - iy)) * t_dy : inf;
  // Bounded by the cells between the two ends (plus one for rounding).
  const long max_steps = std::abs(ex - ix) + std::abs(ey - iy) + 1;
  for (long n = 0; n < max_steps; ++n) {
    if (ix == ex && iy == ey) break;
    if (in_bounds(ix, iy)) add_log_odds(ix, iy, l_miss, model.max_log_odds);
    if (t_mx < t_my) {
      t_mx += t_dx;
      ix += step_x;
    } else {
      t_my += t_dy;
      iy += step_y;
    }
  }
  if (in_bounds(ex, ey)) add_log_odds(ex, ey, hit ? l_hit : l_miss, model.max_log_odds);
}

void OccupancyGrid::insert_scan(const LaserScan& scan, const Pose2& sensor_pose,
                                const InverseSensorModel& model) {
  const Eigen::Vector2d from = sensor_pose.translation();
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = scan.beam_angle_rad(i);
    const Eigen::Vector2d dir{std::cos(a), std::sin(a)};
    if (scan.is_return(i)) {
      insert_ray(from, sensor_pose.apply(dir * static_cast<double>(scan.ranges_m[i])), true, model);
    } else if (model.clear_no_return &&
               !(std::isfinite(scan.ranges_m[i]) &&
                 static_cast<double>(scan.ranges_m[i]) < scan.range_min_m)) {
      insert_ray(from, sensor_pose.apply(dir * scan.range_max_m), false, model);
    }
  }
}

cv::Mat OccupancyGrid::probability_image() const {
  cv::Mat img(height_, width_, CV_32F);
  for (int iy = 0; iy < height_; ++iy) {
    float* row = img.ptr<float>(iy);
    for (int ix = 0; ix < width_; ++ix)
      row[ix] = static_cast<float>(probability(ix, iy));
  }
  return img;
}

}  // namespace vergence::grid
