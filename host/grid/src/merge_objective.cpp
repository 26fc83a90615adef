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

namespace {

std::vector<Eigen::Vector2d> subsample(const std::vector<Eigen::Vector2d>& pts, int max_points) {
  const std::size_t stride =
      std::max<std::size_t>(1, pts.size() / static_cast<std::size_t>(std::max(1, max_points)));
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < pts.size(); i += stride)
    out.push_back(pts[i]);
  return out;
}

std::vector<int> sorted_radii(const MergeObjectiveOptions& o) {
  // fields[1] is the finest coarse level: iterate the radii from the smallest.
  std::vector<int> radii;
  for (int r : o.level_radii_cells) {
    if (r > 0) radii.push_back(r);
  }
  std::sort(radii.begin(), radii.end());
  return radii;
}

cv::Mat ellipse(int r) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

}  // namespace

void MergeObjective::build_paper(const OccupancyGrid& a) {
  paper_.origin_inv = a.origin().inverse();
  paper_.inv_res = 1.0 / a.resolution_m();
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
  paper_.fields.push_back(occupancy_of_a(options_.unknown_value));
  paper_.outside.push_back(options_.unknown_value);
  const cv::Mat coarse_base = occupancy_of_a(options_.coarse_unknown_value);
  for (int r : sorted_radii(options_)) {
    cv::Mat dilated;
    cv::dilate(coarse_base, dilated, ellipse(r), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(options_.coarse_unknown_value));
    cv::Mat smooth;
    cv::GaussianBlur(dilated, smooth, cv::Size(0, 0), 0.5 * r, 0.5 * r, cv::BORDER_REPLICATE);
    paper_.fields.push_back(smooth);
    paper_.outside.push_back(options_.coarse_unknown_value);
  }
}

MergeObjective::Target MergeObjective::build_robust(const OccupancyGrid& m,
                                                    const MergeObjectiveOptions& o) {
  Target t;
  t.origin_inv = m.origin().inverse();
  t.inv_res = 1.0 / m.resolution_m();
  // Occupied evidence 2p - 1 on occupied cells, free evidence 1 - 2p on free cells; unknown 0.
  cv::Mat occupied(m.height(), m.width(), CV_32F, cv::Scalar(0.0));
  cv::Mat free(m.height(), m.width(), CV_32F, cv::Scalar(0.0));
  for (int iy = 0; iy < m.height(); ++iy) {
    float* occ = occupied.ptr<float>(iy);
    float* fr = free.ptr<float>(iy);
    for (int ix = 0; ix < m.width(); ++ix) {
      if (!m.is_known(ix, iy)) continue;
      const double p = m.probability(ix, iy);
      if (p > 0.5) {
        occ[ix] = static_cast<float>(2.0 * p - 1.0);
      } else {
        fr[ix] = static_cast<float>(1.0 - 2.0 * p);
      }
    }
  }
  const double w = o.free_penalty;
  // Level 0: free only where the 3 × 3 neighbourhood is free (erosion), so that a point beside a
  // thin wall is not punished for the wall's cell-by-cell partial agreement.
  cv::Mat free0;
  cv::erode(free, free0, ellipse(1), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0.0));
  t.fields.push_back(occupied - w * free0);
  t.outside.push_back(0.0);
  // Coarse levels: the best occupied evidence within r, and free only r deep into free space.
  for (int r : sorted_radii(o)) {
    cv::Mat occ_r;
    cv::dilate(occupied, occ_r, ellipse(r), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(0.0));
    cv::Mat free_r;
    cv::erode(free, free_r, ellipse(r), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0.0));
    cv::Mat field = occ_r - w * free_r;
    cv::Mat smooth;
    cv::GaussianBlur(field, smooth, cv::Size(0, 0), 0.5 * r, 0.5 * r, cv::BORDER_CONSTANT);
    t.fields.push_back(smooth);
    t.outside.push_back(0.0);
  }
  return t;
}

MergeObjective::MergeObjective(const OccupancyGrid& a, const OccupancyGrid& b,
                               MergeObjectiveOptions options)
    : options_(std::move(options)) {
  if (a.empty() || b.empty()) throw std::invalid_argument("MergeObjective: empty map");
  build_paper(a);
  // B's points in B's map frame: cell centres are in the map frame already.
  points_ = local_maximum_cells(b, options_.occupied_threshold);
  coarse_points_ = subsample(points_, options_.coarse_max_points);
  if (options_.kind == MergeObjectiveKind::robust) {
    robust_ = build_robust(a, options_);
    if (options_.symmetric) {
      robust_b_ = build_robust(b, options_);
      points_a_ = local_maximum_cells(a, options_.occupied_threshold);
      coarse_points_a_ = subsample(points_a_, options_.coarse_max_points);
    }
  }
}

double MergeObjective::sum_points(const Target& target, const Pose2& pts_in_map, int level,
                                  const std::vector<Eigen::Vector2d>& pts) {
  const cv::Mat& f = target.fields[static_cast<std::size_t>(level)];
  // grid = (origin⁻¹ ∘ pts_in_map)(p) / res, as one affine map.
  const Pose2 t = target.origin_inv.compose(pts_in_map);
  const double c = std::cos(t.theta) * target.inv_res;
  const double s = std::sin(t.theta) * target.inv_res;
  const double tx = t.x * target.inv_res;
  const double ty = t.y * target.inv_res;
  const double w = f.cols;
  const double h = f.rows;
  const double outside = target.outside[static_cast<std::size_t>(level)];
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
  if (options_.kind == MergeObjectiveKind::paper) {
    if (pts.empty()) return 0.0;
    return sum_points(paper_, b_in_a, level, pts) / static_cast<double>(pts.size());
  }
  // Robust: divided by all the points, so points beyond the other map (0) dilute the score.
  double score = 0.0;
  int terms = 0;
  if (!pts.empty()) {
    score += sum_points(robust_, b_in_a, level, pts) / static_cast<double>(pts.size());
    ++terms;
  }
  const auto& pts_a = level == 0 ? points_a_ : coarse_points_a_;
  if (options_.symmetric && !pts_a.empty()) {
    score +=
        sum_points(robust_b_, b_in_a.inverse(), level, pts_a) / static_cast<double>(pts_a.size());
    ++terms;
  }
  return terms > 0 ? score / terms : 0.0;
}

double MergeObjective::sum(const Pose2& b_in_a) const {
  return sum_points(paper_, b_in_a, 0, points_);
}

double MergeObjective::paper_score(const Pose2& b_in_a) const {
  return points_.empty() ? 0.0 : sum(b_in_a) / static_cast<double>(points_.size());
}

}  // namespace vergence::grid
