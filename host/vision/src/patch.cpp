#include "vergence/vision/patch.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vergence::vision {

namespace {

double patch_sd(const cv::Mat& p) {
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(p, mean, sd);
  return sd[0];
}

// Integral images of one ROI, for O(1) window SDs.
struct WindowStats {
  cv::Mat sum;
  cv::Mat sqsum;
  int size = 0;
  explicit WindowStats(const cv::Mat& roi, int patch) : size(patch) {
    cv::integral(roi, sum, sqsum, CV_64F, CV_64F);
  }
  // SD of the window whose top-left corner is (x, y) in the ROI.
  double sd(int x, int y) const {
    const auto box = [&](const cv::Mat& m) {
      return m.at<double>(y + size, x + size) - m.at<double>(y, x + size) -
             m.at<double>(y + size, x) + m.at<double>(y, x);
    };
    const double n = static_cast<double>(size * size);
    const double mean = box(sum) / n;
    return std::sqrt(std::max(0.0, box(sqsum) / n - mean * mean));
  }
};

// Parabola through three samples: offset of the extremum from the middle one, in [-0.5, 0.5].
double parabola_offset(double left, double mid, double right) {
  const double den = left - 2.0 * mid + right;
  if (std::abs(den) < 1e-12) return 0.0;
  return std::clamp(0.5 * (left - right) / den, -0.5, 0.5);
}

// Best correlation inside `mask` (CV_8U, same size as `scores`) whose window SD is large
// enough; fills `out` with the sub-pixel position (ROI coordinates of the window centre).
void best_in_mask(const cv::Mat& scores, const cv::Mat& mask, const WindowStats& stats,
                  const PatchOptions& opts, const cv::Point& roi_origin, PatchMatch& out) {
  const int half = opts.patch_size_px / 2;
  double best = -2.0;
  cv::Point best_at{-1, -1};
  int searched = 0;
  for (int y = 0; y < scores.rows; ++y) {
    const float* s = scores.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < scores.cols; ++x) {
      if (m[x] == 0) continue;
      ++searched;
      const double v = static_cast<double>(s[x]);
      if (v <= best) continue;
      if (stats.sd(x, y) < opts.min_patch_sd) continue;
      best = v;
      best_at = {x, y};
    }
  }
  out.windows_searched = searched;
  if (best_at.x < 0) {
    out.failure = MatchFailure::no_match;
    return;
  }
  out.nssd = 2.0 * (1.0 - best);
  if (out.nssd > opts.max_nssd) {
    out.failure = MatchFailure::no_match;
    return;
  }
  const auto at = [&](int x, int y) { return static_cast<double>(scores.at<float>(y, x)); };
  double dx = 0.0;
  double dy = 0.0;
  if (best_at.x > 0 && best_at.x + 1 < scores.cols) {
    dx = parabola_offset(at(best_at.x - 1, best_at.y), best, at(best_at.x + 1, best_at.y));
  }
  if (best_at.y > 0 && best_at.y + 1 < scores.rows) {
    dy = parabola_offset(at(best_at.x, best_at.y - 1), best, at(best_at.x, best_at.y + 1));
  }
  out.failure = MatchFailure::none;
  out.position_px = {roi_origin.x + best_at.x + half + dx, roi_origin.y + best_at.y + half + dy};
}

}  // namespace

const char* to_string(MatchFailure f) {
  switch (f) {
    case MatchFailure::none:
      return "matched";
    case MatchFailure::outside_image:
      return "search region outside the image";
    case MatchFailure::flat_patch:
      return "patch has too little texture";
    case MatchFailure::no_match:
      return "no window under the NSSD threshold";
  }
  return "unknown";
}

cv::Rect central_region(cv::Size image, double fraction) {
  const int w = static_cast<int>(image.width * fraction);
  const int h = static_cast<int>(image.height * fraction);
  return {(image.width - w) / 2, (image.height - h) / 2, w, h};
}

cv::Mat extract_patch(const cv::Mat& gray, const Eigen::Vector2d& centre_px, int patch_size_px) {
  const int half = patch_size_px / 2;
  const int x = static_cast<int>(std::lround(centre_px.x())) - half;
  const int y = static_cast<int>(std::lround(centre_px.y())) - half;
  if (x < 0 || y < 0 || x + patch_size_px > gray.cols || y + patch_size_px > gray.rows) {
    return {};
  }
  return gray(cv::Rect(x, y, patch_size_px, patch_size_px)).clone();
}

std::vector<PatchCandidate> find_best_patches(const cv::Mat& gray, const cv::Rect& region,
                                              int count, const PatchOptions& opts) {
  std::vector<PatchCandidate> out;
  CV_Assert(gray.type() == CV_8UC1);
  const int size = opts.patch_size_px;
  const int half = size / 2;
  // Centres whose whole patch lies in the image and in the region.
  const cv::Rect centres =
      region & cv::Rect(half + 1, half + 1, gray.cols - 2 * half - 2, gray.rows - 2 * half - 2);
  if (centres.width <= 0 || centres.height <= 0 || count <= 0) return out;
  // cornerMinEigenVal with blockSize = patch size: the smaller eigenvalue of the gradient
  // matrix summed over the patch (Shi and Tomasi), computed on the region plus a margin.
  const int margin = half + 1;
  const cv::Rect roi = cv::Rect(centres.x - margin, centres.y - margin, centres.width + 2 * margin,
                                centres.height + 2 * margin) &
                       cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat eig;
  cv::cornerMinEigenVal(gray(roi), eig, size, 3);
  cv::Mat valid =
      eig(cv::Rect(centres.x - roi.x, centres.y - roi.y, centres.width, centres.height));
  cv::Mat scores = valid.clone();
  // Patches flatter than min_patch_sd are never candidates (SceneLib rejects them): the SD of
  // every window from box filters of I and I^2.
  cv::Mat f;
  gray(roi).convertTo(f, CV_32F);
  cv::Mat mean;
  cv::Mat mean2;
  cv::boxFilter(f, mean, CV_32F, cv::Size(size, size));
  cv::boxFilter(f.mul(f), mean2, CV_32F, cv::Size(size, size));
  const cv::Rect inner(centres.x - roi.x, centres.y - roi.y, centres.width, centres.height);
  cv::Mat var = mean2(inner) - mean(inner).mul(mean(inner));
  const double min_var = opts.min_patch_sd * opts.min_patch_sd;
  scores.setTo(cv::Scalar(0.0), var < min_var);
  while (static_cast<int>(out.size()) < count) {
    double best = 0.0;
    cv::Point at;
    cv::minMaxLoc(scores, nullptr, &best, nullptr, &at);
    if (!(best > opts.min_eigenvalue) || best <= 0.0) break;
    out.push_back({{centres.x + at.x, centres.y + at.y}, best});
    // Non-overlapping: no two centres closer than one patch in both directions.
    const cv::Rect suppress =
        cv::Rect(at.x - size + 1, at.y - size + 1, 2 * size - 1, 2 * size - 1) &
        cv::Rect(0, 0, scores.cols, scores.rows);
    scores(suppress).setTo(cv::Scalar(0.0));
  }
  return out;
}

double nssd(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == CV_8UC1 && b.type() == CV_8UC1);
  cv::Scalar ma;
  cv::Scalar sa;
  cv::Scalar mb;
  cv::Scalar sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  if (sa[0] < 1e-9 || sb[0] < 1e-9) return 2.0;
  double acc = 0.0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const double d =
          (a.at<std::uint8_t>(y, x) - ma[0]) / sa[0] - (b.at<std::uint8_t>(y, x) - mb[0]) / sb[0];
      acc += d * d;
    }
  }
  return acc / static_cast<double>(a.total());
}

PatchMatch search_ellipse(const cv::Mat& gray, const cv::Mat& patch, const ImageEllipse& ellipse,
                          const PatchOptions& opts) {
  PatchMatch out;
  CV_Assert(gray.type() == CV_8UC1 && patch.type() == CV_8UC1 && patch.rows == patch.cols);
  const int size = patch.rows;
  const int half = size / 2;
  if (patch_sd(patch) < opts.min_patch_sd) {
    out.failure = MatchFailure::flat_patch;
    return out;
  }
  Eigen::Matrix2d C = ellipse.covariance_px2;
  if (!C.allFinite() || !ellipse.centre_px.allFinite()) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  C += 0.25 * Eigen::Matrix2d::Identity();  // never narrower than half a pixel
  const double n = opts.n_sigma;
  // Half-extents of the ellipse's bounding box: n sqrt(C_xx), n sqrt(C_yy)
  // (SceneLib: 3 / sqrt(Pinv11 - Pinv12^2 / Pinv22)).
  const double hx = std::min(opts.max_search_half_px, n * std::sqrt(C(0, 0)));
  const double hy = std::min(opts.max_search_half_px, n * std::sqrt(C(1, 1)));
  const Eigen::Vector2d c = ellipse.centre_px;
  const int x0 = std::max(half, static_cast<int>(std::ceil(c.x() - hx)));
  const int x1 = std::min(gray.cols - 1 - half, static_cast<int>(std::floor(c.x() + hx)));
  const int y0 = std::max(half, static_cast<int>(std::ceil(c.y() - hy)));
  const int y1 = std::min(gray.rows - 1 - half, static_cast<int>(std::floor(c.y() + hy)));
  if (x1 < x0 || y1 < y0) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  const cv::Rect roi(x0 - half, y0 - half, x1 - x0 + size, y1 - y0 + size);
  const cv::Mat image = gray(roi);
  cv::Mat scores;
  cv::matchTemplate(image, patch, scores, cv::TM_CCOEFF_NORMED);
  const Eigen::Matrix2d Cinv = C.inverse();
  cv::Mat mask(scores.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < scores.rows; ++y) {
    for (int x = 0; x < scores.cols; ++x) {
      const Eigen::Vector2d d{x0 + x - c.x(), y0 + y - c.y()};
      if (d.dot(Cinv * d) <= n * n) mask.at<std::uint8_t>(y, x) = 1;
    }
  }
  if (cv::countNonZero(mask) == 0) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  const WindowStats stats(image, size);
  best_in_mask(scores, mask, stats, opts, roi.tl(), out);
  return out;
}

PatchMatch search_epipolar(const cv::Mat& right_gray, const cv::Mat& patch, const HeadModel& head,
                           const common::HeadAngles& q, const Eigen::Vector2d& left_px,
                           const PatchOptions& opts) {
  PatchMatch out;
  CV_Assert(right_gray.type() == CV_8UC1 && patch.type() == CV_8UC1 && patch.rows == patch.cols);
  const int size = patch.rows;
  const int half = size / 2;
  if (patch_sd(patch) < opts.min_patch_sd) {
    out.failure = MatchFailure::flat_patch;
    return out;
  }
  const CameraPoses poses = camera_poses(head.geometry, q);
  const Eigen::Vector3d origin = poses.left.translation();
  const Eigen::Vector3d dir = poses.left.linear() * head.left.ray(left_px);
  const Eigen::Isometry3d right_from_robot = poses.right.inverse();
  // The epipolar curve: the left ray's points from min to max depth, uniform in inverse depth.
  std::vector<cv::Point> curve;
  constexpr int kSamples = 64;
  const double inv0 = 1.0 / opts.max_depth_m;
  const double inv1 = 1.0 / opts.min_depth_m;
  for (int i = 0; i <= kSamples; ++i) {
    const double depth = 1.0 / (inv0 + (inv1 - inv0) * i / kSamples);
    const auto px = head.right.project(right_from_robot * (origin + depth * dir));
    if (!px || std::abs(px->x()) > 1e5 || std::abs(px->y()) > 1e5) continue;
    curve.emplace_back(static_cast<int>(std::lround(px->x())),
                       static_cast<int>(std::lround(px->y())));
  }
  const int hw = static_cast<int>(std::ceil(opts.epipolar_half_width_px));
  const cv::Rect centres_valid(half, half, right_gray.cols - 2 * half, right_gray.rows - 2 * half);
  if (curve.empty()) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  cv::Rect bound = cv::boundingRect(curve);
  bound = cv::Rect(bound.x - hw, bound.y - hw, bound.width + 2 * hw, bound.height + 2 * hw) &
          centres_valid;
  if (bound.width <= 0 || bound.height <= 0) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  const cv::Rect roi(bound.x - half, bound.y - half, bound.width + size - 1,
                     bound.height + size - 1);
  const cv::Mat image = right_gray(roi);
  cv::Mat scores;
  cv::matchTemplate(image, patch, scores, cv::TM_CCOEFF_NORMED);
  cv::Mat mask(scores.size(), CV_8U, cv::Scalar(0));
  std::vector<cv::Point> shifted;
  shifted.reserve(curve.size());
  for (const auto& p : curve)
    shifted.emplace_back(p.x - bound.x, p.y - bound.y);
  if (shifted.size() == 1) {
    cv::circle(mask, shifted[0], hw, cv::Scalar(1), cv::FILLED);
  } else {
    cv::polylines(mask, shifted, false, cv::Scalar(1), 2 * hw + 1, cv::LINE_8);
  }
  if (cv::countNonZero(mask) == 0) {
    out.failure = MatchFailure::outside_image;
    return out;
  }
  const WindowStats stats(image, size);
  best_in_mask(scores, mask, stats, opts, roi.tl(), out);
  return out;
}

}  // namespace vergence::vision
