#include "vergence/vision/measurement.hpp"

#include <cmath>

namespace vergence::vision {

const char* to_string(MeasureFailure f) {
  switch (f) {
    case MeasureFailure::none:
      return "measured";
    case MeasureFailure::left_not_found:
      return "patch not found in the left ellipse";
    case MeasureFailure::right_not_found:
      return "patch not found in the right ellipse";
    case MeasureFailure::stereo_inconsistent:
      return "left and right matches violate the epipolar constraint";
    case MeasureFailure::no_triangulation:
      return "rays do not meet in front of the cameras";
  }
  return "unknown";
}

const char* to_string(AcquireFailure f) {
  switch (f) {
    case AcquireFailure::none:
      return "acquired";
    case AcquireFailure::no_candidate:
      return "no textured patch in the search region";
    case AcquireFailure::no_stereo_match:
      return "no epipolar match in the right image";
    case AcquireFailure::lost:
      return "patch lost after a fixation saccade";
    case AcquireFailure::no_triangulation:
      return "rays do not meet in front of the cameras";
  }
  return "unknown";
}

double epipolar_error_px(const HeadModel& head, const common::HeadAngles& q,
                         const Eigen::Vector2d& px_left, const Eigen::Vector2d& px_right) {
  const CameraPoses poses = camera_poses(head.geometry, q);
  const Eigen::Isometry3d right_from_left = poses.right.inverse() * poses.left;
  const Eigen::Matrix3d R = right_from_left.linear();
  const Eigen::Vector3d t = right_from_left.translation();
  Eigen::Matrix3d tx;
  tx << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  const Eigen::Matrix3d E = tx * R;  // x_R^T E x_L = 0
  const Eigen::Vector2d l2 = head.left.undistort_pixel(px_left);
  const Eigen::Vector2d r2 = head.right.undistort_pixel(px_right);
  const Eigen::Vector3d line = E * Eigen::Vector3d{l2.x(), l2.y(), 1.0};
  const double n = std::hypot(line.x(), line.y());
  if (!(n > 0.0)) return 0.0;
  const double d = std::abs(Eigen::Vector3d{r2.x(), r2.y(), 1.0}.dot(line)) / n;
  return d * 0.5 * (head.right.fx_px + head.right.fy_px);
}

FeatureMeasurement measure_feature(const HeadModel& head, const StereoFrame& frame,
                                   const cv::Mat& patch, const StereoEllipses& search,
                                   const FrontEndOptions& opts) {
  FeatureMeasurement out;
  out.left = search_ellipse(frame.left, patch, search.left, opts.patch);
  if (!out.left.ok()) {
    out.failure = MeasureFailure::left_not_found;
    return out;
  }
  out.right = search_ellipse(frame.right, patch, search.right, opts.patch);
  if (!out.right.ok()) {
    out.failure = MeasureFailure::right_not_found;
    return out;
  }
  out.epipolar_error_px =
      epipolar_error_px(head, frame.joints, out.left.position_px, out.right.position_px);
  if (out.epipolar_error_px > opts.max_epipolar_error_px) {
    out.failure = MeasureFailure::stereo_inconsistent;
    return out;
  }
  const auto m =
      measure_ideal(head, frame.joints, out.left.position_px, out.right.position_px, opts.noise);
  if (!m) {
    out.failure = MeasureFailure::no_triangulation;
    return out;
  }
  out.measurement = *m;
  return out;
}

StereoCandidate find_stereo_candidate(const HeadModel& head, const StereoFrame& frame,
                                      const cv::Rect& region, const FrontEndOptions& opts) {
  StereoCandidate out;
  constexpr int kCandidates = 4;
  const auto candidates = find_best_patches(frame.left, region, kCandidates, opts.patch);
  if (candidates.empty()) {
    out.failure = AcquireFailure::no_candidate;
    return out;
  }
  out.failure = AcquireFailure::no_stereo_match;
  for (const auto& c : candidates) {
    const cv::Mat patch = extract_patch(frame.left, c.centre_px, opts.patch.patch_size_px);
    if (patch.empty()) continue;
    const PatchMatch m =
        search_epipolar(frame.right, patch, head, frame.joints, c.centre_px, opts.patch);
    if (!m.ok()) continue;
    const auto p = triangulate(head, frame.joints, c.centre_px, m.position_px);
    if (!p) {
      out.failure = AcquireFailure::no_triangulation;
      continue;
    }
    out.failure = AcquireFailure::none;
    out.left = c;
    out.right = m;
    out.patch = patch;
    out.point_robot = *p;
    return out;
  }
  return out;
}

AcquireResult acquire_feature(const HeadModel& head, const StereoFrame& frame,
                              const cv::Rect& region, const SaccadeAndCapture& saccade,
                              const FrontEndOptions& opts) {
  AcquireResult out;
  const StereoCandidate cand = find_stereo_candidate(head, frame, region, opts);
  if (cand.failure != AcquireFailure::none) {
    out.failure = cand.failure;
    return out;
  }
  AcquiredFeature& f = out.feature;
  f.patch = cand.patch;
  f.first_left_px = cand.left.centre_px;
  Eigen::Vector3d point = cand.point_robot;
  const double s2 = opts.refind_sigma_px * opts.refind_sigma_px;
  for (int it = 1; it <= opts.max_fixation_iterations; ++it) {
    const StereoFrame fixated = saccade(fixate(head.geometry, point));
    const StereoProjection predicted = project(head, fixated.joints, point);
    if (!predicted.left || !predicted.right) {
      out.failure = AcquireFailure::lost;
      return out;
    }
    StereoEllipses search;
    search.left = {*predicted.left, s2 * Eigen::Matrix2d::Identity()};
    search.right = {*predicted.right, s2 * Eigen::Matrix2d::Identity()};
    const FeatureMeasurement m = measure_feature(head, fixated, f.patch, search, opts);
    f.iterations = it;
    if (!m.ok()) {
      out.failure = m.failure == MeasureFailure::no_triangulation ? AcquireFailure::no_triangulation
                                                                  : AcquireFailure::lost;
      return out;
    }
    f.measurement = m.measurement;
    f.fixation = fixated.joints;
    point = m.measurement.point_robot;
    const Eigen::Vector2d cl{head.left.cx_px, head.left.cy_px};
    const Eigen::Vector2d cr{head.right.cx_px, head.right.cy_px};
    if ((m.left.position_px - cl).norm() <= opts.fixation_tolerance_px &&
        (m.right.position_px - cr).norm() <= opts.fixation_tolerance_px) {
      f.converged = true;
      break;
    }
  }
  return out;
}

}  // namespace vergence::vision
