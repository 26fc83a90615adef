// Occupancy grid in log-odds (Li & Nashashibi 2012, §II-A; Thrun et al., Probabilistic
// Robotics ch. 9). Cell (0, 0) is at the map origin, rows run along +Y, columns along +X, exactly
// as nav_msgs/OccupancyGrid lays them out. Probabilities are in [0, 1]; 0.5 is unknown.
#pragma once

#include "vergence/grid/pose2.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace vergence::grid {

// One planar laser scan in its sensor frame (sensor_msgs/LaserScan): beam i points at
// angle_min_rad + i * angle_increment_rad (counter-clockwise from the sensor's +X).
struct LaserScan {
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;  // NaN, inf, or outside [range_min, range_max): no return

  double beam_angle_rad(std::size_t i) const {
    return angle_min_rad + static_cast<double>(i) * angle_increment_rad;
  }
  bool is_return(std::size_t i) const;
  // The end points of the returns, in the sensor frame.
  std::vector<Eigen::Vector2d> points() const;
};

// The inverse sensor model of a laser beam (Probabilistic Robotics, Table 9.2): cells crossed by
// the beam become more likely free, the cell of the hit more likely occupied.
struct InverseSensorModel {
  double prob_hit = 0.7;        // P(occupied | beam ends in the cell)
  double prob_miss = 0.4;       // P(occupied | beam crosses the cell)
  double max_log_odds = 4.6;    // clamp: |log-odds| <= this (p in [0.01, 0.99])
  bool clear_no_return = true;  // a beam without a return clears space up to range_max_m
};

inline double log_odds_of(double p) {
  return std::log(p / (1.0 - p));
}
inline double probability_of(double log_odds) {
  return 1.0 / (1.0 + std::exp(-log_odds));
}

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  // width × height cells of resolution_m; `origin` is the pose of cell (0, 0)'s outer corner in
  // the map frame (map_server's `origin`).
  OccupancyGrid(int width, int height, double resolution_m, Pose2 origin = {});

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  const Pose2& origin() const { return origin_; }
  void set_origin(const Pose2& origin) { origin_ = origin; }
  bool empty() const { return cells_.empty(); }

  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(ix);
  }

  // Map frame (metres) <-> continuous grid coordinates (cells; the centre of cell (i, j) is at
  // (i + 0.5, j + 0.5)).
  Eigen::Vector2d map_to_grid(const Eigen::Vector2d& p_map) const;
  Eigen::Vector2d grid_to_map(const Eigen::Vector2d& g) const;
  Eigen::Vector2d cell_center(int ix, int iy) const { return grid_to_map({ix + 0.5, iy + 0.5}); }
  std::optional<Eigen::Vector2i> cell_of(const Eigen::Vector2d& p_map) const;

  float log_odds(int ix, int iy) const { return cells_[index(ix, iy)]; }
  void set_log_odds(int ix, int iy, float l) { cells_[index(ix, iy)] = l; }
  double probability(int ix, int iy) const {
    return probability_of(static_cast<double>(log_odds(ix, iy)));
  }
  void set_probability(int ix, int iy, double p, double max_log_odds = 4.6);
  // Probability at a map-frame point (nearest cell); `outside` beyond the grid.
  double probability_at(const Eigen::Vector2d& p_map, double outside = 0.5) const;
  bool is_known(int ix, int iy) const { return log_odds(ix, iy) != 0.0F; }

  // Ray-casts the scan taken from `sensor_pose` (in the map frame) into the grid (§II-A).
  void insert_scan(const LaserScan& scan, const Pose2& sensor_pose,
                   const InverseSensorModel& model = {});
  // One beam from `from` to `to` (map frame); `hit` marks the end cell occupied.
  void insert_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit,
                  const InverseSensorModel& model);

  // Probabilities as a CV_32F image, row r = grid row r (no flip).
  cv::Mat probability_image() const;
  const std::vector<float>& log_odds_data() const { return cells_; }
  std::vector<float>& log_odds_data() { return cells_; }

 private:
  void add_log_odds(int ix, int iy, double delta, double max_log_odds);

  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.05;
  Pose2 origin_{};
  std::vector<float> cells_;  // log-odds, 0 = unknown
};

}  // namespace vergence::grid
