#include "vergence/grid/map_merge.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace vergence::grid {
namespace {

// Bounds (in A's grid cells) of B's corners moved into A.
void extend_bounds(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a,
                   Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = {0.0, 0.0};
  hi = {a.width(), a.height()};
  const double bw = b.width();
  const double bh = b.height();
  for (const Eigen::Vector2d& c : {Eigen::Vector2d{0, 0}, Eigen::Vector2d{bw, 0},
                                   Eigen::Vector2d{0, bh}, Eigen::Vector2d{bw, bh}}) {
    const Eigen::Vector2d g = a.map_to_grid(b_in_a.apply(b.grid_to_map(c)));
    lo = lo.cwiseMin(g);
    hi = hi.cwiseMax(g);
  }
}

bool extent_fits(double w, double h) {
  return std::isfinite(w) && std::isfinite(h) && w <= kMaxMergeCells && h <= kMaxMergeCells &&
         w * h <= kMaxMergedCells;
}

}  // namespace

bool MergeExtent::fits() const {
  return extent_fits(width_cells, height_cells);
}

MergeExtent merge_extent_bound(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& prior,
                               double spread_xy_m) {
  // B's content lies within radius_m of B's map frame origin, which lies within the square of
  // half-side spread_xy_m around prior: a disc of radius radius_m + sqrt(2) spread around it.
  double radius_m = 0.0;
  const double bw = b.width();
  const double bh = b.height();
  for (const Eigen::Vector2d& c : {Eigen::Vector2d{0, 0}, Eigen::Vector2d{bw, 0},
                                   Eigen::Vector2d{0, bh}, Eigen::Vector2d{bw, bh}}) {
    radius_m = std::max(radius_m, b.grid_to_map(c).norm());
  }
  radius_m += std::sqrt(2.0) * std::abs(spread_xy_m);
  const Eigen::Vector2d centre = a.map_to_grid({prior.x, prior.y});
  const double r = radius_m / a.resolution_m();
  const double lo_x = std::min(0.0, centre.x() - r);
  const double lo_y = std::min(0.0, centre.y() - r);
  const double hi_x = std::max(static_cast<double>(a.width()), centre.x() + r);
  const double hi_y = std::max(static_cast<double>(a.height()), centre.y() + r);
  return {std::ceil(hi_x - lo_x) + 1.0, std::ceil(hi_y - lo_y) + 1.0};
}

OccupancyGrid merge_grids(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a) {
  Eigen::Vector2d lo;
  Eigen::Vector2d hi;
  extend_bounds(a, b, b_in_a, lo, hi);
  // In double first: a huge resolution or a far origin must not wrap an int.
  const double lo_x = std::floor(lo.x());
  const double lo_y = std::floor(lo.y());
  const double w_cells = std::ceil(hi.x()) - lo_x;
  const double h_cells = std::ceil(hi.y()) - lo_y;
  if (!extent_fits(w_cells, h_cells)) {
    throw std::length_error(
        "the merged map would be " + std::to_string(w_cells) + " x " + std::to_string(h_cells) +
        " cells; at most " + std::to_string(kMaxMergeCells) + " a side and " +
        std::to_string(static_cast<long long>(kMaxMergedCells)) + " in all are made");
  }
  const int x0 = static_cast<int>(lo_x);
  const int y0 = static_cast<int>(lo_y);
  const int w = static_cast<int>(w_cells);
  const int h = static_cast<int>(h_cells);
  const Pose2 origin = a.origin().compose(Pose2{x0 * a.resolution_m(), y0 * a.resolution_m(), 0.0});
  OccupancyGrid out(w, h, a.resolution_m(), origin);
  const Pose2 a_in_b = b_in_a.inverse();
  constexpr double kMaxLogOdds = 4.6;
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const int ax = ix + x0;
      const int ay = iy + y0;
      double l = 0.0;
      bool known = false;
      if (a.in_bounds(ax, ay) && a.is_known(ax, ay)) {
        l += static_cast<double>(a.log_odds(ax, ay));
        known = true;
      }
      if (const auto bc = b.cell_of(a_in_b.apply(out.cell_center(ix, iy)));
          bc && b.is_known(bc->x(), bc->y())) {
        l += static_cast<double>(b.log_odds(bc->x(), bc->y()));
        known = true;
      }
      if (known) {
        l = std::clamp(l, -kMaxLogOdds, kMaxLogOdds);
        out.set_log_odds(ix, iy, l == 0.0 ? 1e-6F : static_cast<float>(l));
      }
    }
  }
  return out;
}

cv::Mat overlay_image(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& b_in_a) {
  cv::Mat img(a.height(), a.width(), CV_8UC3, cv::Scalar(128, 128, 128));
  const Pose2 a_in_b = b_in_a.inverse();
  for (int iy = 0; iy < a.height(); ++iy) {
    auto* row = img.ptr<cv::Vec3b>(a.height() - 1 - iy);
    for (int ix = 0; ix < a.width(); ++ix) {
      const bool a_known = a.is_known(ix, iy);
      const bool a_occ = a_known && a.probability(ix, iy) > 0.6;
      bool b_known = false;
      bool b_occ = false;
      if (const auto bc = b.cell_of(a_in_b.apply(a.cell_center(ix, iy)))) {
        b_known = b.is_known(bc->x(), bc->y());
        b_occ = b_known && b.probability(bc->x(), bc->y()) > 0.6;
      }
      cv::Vec3b c(128, 128, 128);  // BGR
      if (a_known || b_known) c = {230, 230, 230};
      if (a_occ && b_occ) {
        c = {0, 220, 255};
      } else if (a_occ) {
        c = {40, 40, 220};
      } else if (b_occ) {
        c = {40, 180, 40};
      }
      row[ix] = c;
    }
  }
  return img;
}

cv::Mat overlay_before_after(const OccupancyGrid& a, const OccupancyGrid& b, const Pose2& before,
                             const Pose2& after) {
  const cv::Mat l = overlay_image(a, b, before);
  const cv::Mat r = overlay_image(a, b, after);
  cv::Mat out;
  cv::hconcat(std::vector<cv::Mat>{l, cv::Mat(l.rows, 4, CV_8UC3, cv::Scalar(0, 0, 0)), r}, out);
  const double scale = std::max(0.4, l.rows / 400.0);
  cv::putText(out, "before", {5, static_cast<int>(20 * scale)}, cv::FONT_HERSHEY_SIMPLEX,
              0.6 * scale, {0, 0, 0}, 1);
  cv::putText(out, "after", {l.cols + 9, static_cast<int>(20 * scale)}, cv::FONT_HERSHEY_SIMPLEX,
              0.6 * scale, {0, 0, 0}, 1);
  return out;
}

}  // namespace vergence::grid
