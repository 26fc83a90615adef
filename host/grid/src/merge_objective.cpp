#include "vergence/grid/merge_objective.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace vergence::grid {

std::vector<Eigen::Vector2d> local_maximum_cells(const OccupancyGrid& grid, double threshold) {
  std::vector<Eigen::Vector2d> pts;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const float l = grid.log_odds(ix, iy);
      if (grid.probability(ix, iy) <= threshold) continue;
      bool is_max = true;
      for (int dy = -1; dy <= 1 && is_max; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx != 0 || dy != 0) && grid.in_bounds(ix + dx, iy + dy) &&
              grid.log_odds(ix + dx, iy + dy) > l) {
            is_max = false;
            break;
          }
        }
      }
      if (is_max) pts.push_back(grid.cell_center(ix, iy));
    }
  }
  return pts;
}

MergeObjective::MergeObjective(const OccupancyGrid& a, const OccupancyGrid& b,
                               MergeObjectiveOptions options)
    : options_(std::move(options)),
      a_origin_inv_(a.origin().inverse()),
      a_inv_res_(1.0 / a.resolution_m()) {
  if (a.empty() || b.empty()) throw std::invalid_argument("MergeObjective: empty map");
  auto occupancy_of_a = [&](double unknown) {
    cv::Mat m(a.height(), a.width(), CV_32F);
    for (int iy = 0; iy < a.height(); ++iy) {
      float* row = m.ptr<float>(iy);
      for (int ix = 0; ix < a.width(); ++ix) {
        row[ix] = static_cast<float>(a.is_known(ix, iy) ? a.probability(ix, iy) : unknown);
      }
    }
    return m;
  };
  fields_.push_back(occupancy_of_a(options_.unknown_value));
  outside_.push_back(options_.unknown_value);
  const cv::Mat coarse_base = occupancy_of_a(options_.coarse_unknown_value);
  // fields_[1] is the finest coarse level: iterate the radii from the smallest.
  std::vector<int> radii = options_.level_radii_cells;
  std::sort(radii.begin(), radii.end());
  for (int r : radii) {
    if (r <= 0) continue;
    cv::Mat dilated;
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::dilate(coarse_base, dilated, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(options_.coarse_unknown_value));
    cv::Mat smooth;
    cv::GaussianBlur(dilated, smooth, cv::Size(0, 0), 0.5 * r, 0.5 * r, cv::BORDER_REPLICATE);
    fields_.push_back(smooth);
    outside_.push_back(options_.coarse_unknown_value);
  }
  points_ = local_maximum_cells(b, options_.occupied_threshold);
  // B's points in B's map frame: cell centres are in the map frame already.
  const std::size_t stride = std::max<std::size_t>(
      1, points_.size() / static_cast<std::size_t>(std::max(1, options_.coarse_max_points)));
  for (std::size_t i = 0; i < points_.size(); i += stride)
    coarse_points_.push_back(points_[i]);
}

double MergeObjective::sum_points(const Pose2& b_in_a, int level,
                                  const std::vector<Eigen::Vector2d>& pts) const {
  const cv::Mat& f = fields_[static_cast<std::size_t>(level)];
  // grid_A = (A.origin⁻¹ ∘ b_in_a)(p_B) / res, as one affine map.
  const Pose2 t = a_origin_inv_.compose(b_in_a);
  const double c = std::cos(t.theta) * a_inv_res_;
  const double s = std::sin(t.theta) * a_inv_res_;
  const double tx = t.x * a_inv_res_;
  const double ty = t.y * a_inv_res_;
  const double w = f.cols;
  const double h = f.rows;
  const double outside = outside_[static_cast<std::size_t>(level)];
  double sum = 0.0;
  for (const auto& p : pts) {
    const double gx = c * p.x() - s * p.y() + tx;
    const double gy = s * p.x() + c * p.y() + ty;
    if (gx >= 0.0 && gy >= 0.0 && gx < w && gy < h) {
      sum += static_cast<double>(f.ptr<float>(static_cast<int>(gy))[static_cast<int>(gx)]);
    } else {
      sum += outside;
    }
  }
  return sum;
}

double MergeObjective::evaluate(const Pose2& b_in_a, int level) const {
  level = std::clamp(level, 0, levels() - 1);
  const auto& pts = level == 0 ? points_ : coarse_points_;
  if (pts.empty()) return 0.0;
  return sum_points(b_in_a, level, pts) / static_cast<double>(pts.size());
}

double MergeObjective::sum(const Pose2& b_in_a) const {
  return sum_points(b_in_a, 0, points_);
}

}  // namespace vergence::grid
