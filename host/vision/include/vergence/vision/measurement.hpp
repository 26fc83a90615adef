// The active-vision front end (Davison & Murray 2002, sections III-A..C): acquire a new feature
// (Shi-Tomasi patch in the left image, epipolar match in the right, fixate and iterate), and
// measure a known feature (NSSD search inside the ellipses S projects into both images, stereo
// consistency, idealised (alpha, e, gamma) with its noise).
#pragma once

#include "vergence/vision/head.hpp"
#include "vergence/vision/patch.hpp"
#include "vergence/vision/sources.hpp"

#include <functional>
#include <optional>
#include <string>

namespace vergence::vision {

struct FrontEndOptions {
  PatchOptions patch;
  MeasurementNoiseOptions noise;
  // Stereo consistency: the right match's distance from the left match's epipolar line.
  double max_epipolar_error_px = 2.5;
  // Fixation iteration: stop when both matches are this close to their principal points.
  double fixation_tolerance_px = 1.0;
  int max_fixation_iterations = 6;
  // Re-finding the patch after each saccade: SD (pixels) of the prediction from the last
  // triangulation; the search uses n_sigma times this.
  double refind_sigma_px = 6.0;
};

enum class MeasureFailure {
  none = 0,
  left_not_found,
  right_not_found,
  stereo_inconsistent,  // matches exist but do not satisfy the epipolar coupling
  no_triangulation,     // rays parallel or behind a camera
};
const char* to_string(MeasureFailure f);

struct FeatureMeasurement {
  MeasureFailure failure = MeasureFailure::none;
  PatchMatch left;
  PatchMatch right;
  double epipolar_error_px = 0.0;
  IdealMeasurement measurement;  // valid when ok()
  bool ok() const { return failure == MeasureFailure::none; }
};

// Distance (right-image pixels) of px_right from the epipolar line of px_left at joint angles q.
double epipolar_error_px(const HeadModel& head, const common::HeadAngles& q,
                         const Eigen::Vector2d& px_left, const Eigen::Vector2d& px_right);

// Measures a saved patch in a stereo frame inside the given image ellipses.
FeatureMeasurement measure_feature(const HeadModel& head, const StereoFrame& frame,
                                   const cv::Mat& patch, const StereoEllipses& search,
                                   const FrontEndOptions& opts = {});

// Drives the head to joint angles and returns the stereo frame exposed there (the app wires it
// to the link and a camera source; tests wire it to the renderer).
using SaccadeAndCapture = std::function<StereoFrame(const common::HeadAngles&)>;

struct AcquiredFeature {
  cv::Mat patch;  // saved at first sight, never updated afterwards
  Eigen::Vector2d first_left_px = Eigen::Vector2d::Zero();
  IdealMeasurement measurement;  // from the last (fixated) frame
  common::HeadAngles fixation;   // joint angles of that frame
  int iterations = 0;
  bool converged = false;
};

enum class AcquireFailure {
  none = 0,
  no_candidate,     // nothing textured enough in the search region
  no_stereo_match,  // epipolar search found nothing under the threshold
  lost,             // the patch was not found again after a saccade
  no_triangulation,
};
const char* to_string(AcquireFailure f);

struct AcquireResult {
  AcquireFailure failure = AcquireFailure::none;
  AcquiredFeature feature;
  bool ok() const { return failure == AcquireFailure::none; }
};

// Acquisition: strongest Shi-Tomasi patch in `region` of the left image, epipolar match in
// the right, triangulate, fixate through `saccade`, re-find and re-triangulate until both
// images see it within fixation_tolerance_px of their centres.
AcquireResult acquire_feature(const HeadModel& head, const StereoFrame& frame,
                              const cv::Rect& region, const SaccadeAndCapture& saccade,
                              const FrontEndOptions& opts = {});

// The first two steps only (no head motion): candidate in the left image and its epipolar
// match in the right, triangulated. Used by acquire_feature and by the benchmark.
struct StereoCandidate {
  AcquireFailure failure = AcquireFailure::none;
  PatchCandidate left;
  PatchMatch right;
  cv::Mat patch;
  Eigen::Vector3d point_robot = Eigen::Vector3d::Zero();
};
StereoCandidate find_stereo_candidate(const HeadModel& head, const StereoFrame& frame,
                                      const cv::Rect& region, const FrontEndOptions& opts = {});

}  // namespace vergence::vision
