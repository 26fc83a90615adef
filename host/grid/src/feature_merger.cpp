#include "vergence/grid/feature_merger.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include <cmath>

namespace vergence::grid {

cv::Mat grid_to_feature_image(const OccupancyGrid& grid) {
  cv::Mat img(grid.height(), grid.width(), CV_8U);
  for (int iy = 0; iy < grid.height(); ++iy) {
    auto* row = img.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < grid.width(); ++ix) {
      const double p = grid.probability(ix, iy);
      row[ix] = !grid.is_known(ix, iy) ? 128 : (p > 0.6 ? 0 : (p < 0.4 ? 255 : 128));
    }
  }
  return img;
}

std::optional<FeatureMergeResult> feature_merge(const OccupancyGrid& a, const OccupancyGrid& b,
                                                const FeatureMergerOptions& options) {
  const cv::Mat ia = grid_to_feature_image(a);
  const cv::Mat ib = grid_to_feature_image(b);
  const auto orb = cv::ORB::create(options.orb_features);
  std::vector<cv::KeyPoint> ka;
  std::vector<cv::KeyPoint> kb;
  cv::Mat da;
  cv::Mat db;
  orb->detectAndCompute(ia, cv::noArray(), ka, da);
  orb->detectAndCompute(ib, cv::noArray(), kb, db);
  if (da.empty() || db.empty()) return std::nullopt;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(db, da, knn, 2);
  std::vector<cv::Point2f> pb;
  std::vector<cv::Point2f> pa;
  for (const auto& m : knn) {
    if (m.size() == 2 && static_cast<double>(m[0].distance) <
                             options.ratio_test * static_cast<double>(m[1].distance)) {
      pb.push_back(kb[static_cast<std::size_t>(m[0].queryIdx)].pt);
      pa.push_back(ka[static_cast<std::size_t>(m[0].trainIdx)].pt);
    }
  }
  if (pa.size() < 3) return std::nullopt;
  std::vector<std::uint8_t> inlier_mask;
  const cv::Mat M =
      cv::estimateAffinePartial2D(pb, pa, inlier_mask, cv::RANSAC, options.ransac_threshold_px);
  if (M.empty()) return std::nullopt;
  FeatureMergeResult r;
  r.matches = static_cast<int>(pa.size());
  for (auto v : inlier_mask)
    r.inliers += v != 0 ? 1 : 0;
  const double conf = r.inliers / (8.0 + 0.3 * r.matches);
  if (r.inliers < options.min_inliers || conf < options.min_confidence) return std::nullopt;
  // M maps B's pixel (column, row) = grid (ix, iy) - 0.5 to A's. Grid coordinates:
  // g_A = R g_B + (t + h - R h), h = (0.5, 0.5); drop the scale.
  const double m00 = M.at<double>(0, 0);
  const double m10 = M.at<double>(1, 0);
  r.scale = std::hypot(m00, m10);
  const double th = std::atan2(m10, m00);
  const Pose2 rot{0.0, 0.0, th};
  const Eigen::Vector2d h{0.5, 0.5};
  const Eigen::Vector2d tg =
      Eigen::Vector2d{M.at<double>(0, 2), M.at<double>(1, 2)} + h - rot.apply(h);
  // In metres: grid_A (res_A) <- grid_B (res_B). Assume the resolutions are equal (the grids
  // of one fleet); the B side is rescaled otherwise.
  const Pose2 gA_from_gB{tg.x() * a.resolution_m(), tg.y() * a.resolution_m(), th};
  r.b_in_a = a.origin().compose(gA_from_gB).compose(b.origin().inverse());
  return r;
}

}  // namespace vergence::grid
