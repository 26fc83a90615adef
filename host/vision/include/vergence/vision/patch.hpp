// Image patches (Davison & Murray 2002, section III-A; SceneLib SceneImproc): Shi-Tomasi
// selection of 15x15 patches by the smaller eigenvalue of their gradient matrix, and normalised
// SSD search for a saved patch inside an image ellipse or along an epipolar band.
//
// Normalised SSD of patches a, b with N pixels, each normalised to zero mean and unit SD:
//   nssd = (1/N) sum ((a - mean a)/sd a - (b - mean b)/sd b)^2 = 2 (1 - rho),
// rho the correlation coefficient; 0 is a perfect match, and a match is accepted below
// CORRTHRESH2 = 0.4 (rho >= 0.8).
#pragma once

#include "vergence/vision/head.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace vergence::vision {

struct PatchOptions {
  int patch_size_px = 15;               // BOXSIZE
  double max_nssd = 0.4;                // CORRTHRESH2
  double min_patch_sd = 10.0;           // reject patches / image windows flatter than this (grey)
  double n_sigma = 3.0;                 // NO_SIGMA: search ellipse size
  double max_search_half_px = 120.0;    // bound on the ellipse's half-extent (cost bound)
  double epipolar_half_width_px = 8.0;  // LINESEARCHWIDTH
  double min_depth_m = 0.3;             // epipolar search range along the left ray
  double max_depth_m = 40.0;
  double min_eigenvalue = 0.0;  // Shi-Tomasi floor (sum over the box of squared gradients/8)
};

// A feature candidate from the left image: the patch centre and its Shi-Tomasi score.
struct PatchCandidate {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double min_eigenvalue = 0.0;
};

// The strongest non-overlapping patch_size squares inside `region` (clipped to the image), by
// the smaller eigenvalue of the gradient matrix summed over each square, best first. Patches
// whose grey-level SD is below min_patch_sd are skipped.
std::vector<PatchCandidate> find_best_patches(const cv::Mat& gray, const cv::Rect& region,
                                              int count, const PatchOptions& opts = {});

// The default acquisition region: the central half of the image in each direction
// (SceneLib searches 0.5 of the image for a new patch).
cv::Rect central_region(cv::Size image, double fraction = 0.5);

// Copies the patch centred on an (integer) pixel; empty when it does not fit in the image.
cv::Mat extract_patch(const cv::Mat& gray, const Eigen::Vector2d& centre_px, int patch_size_px);

enum class MatchFailure {
  none = 0,
  outside_image,  // the search region does not overlap the image
  flat_patch,     // the saved patch has too little texture
  no_match,       // nothing in the region under the NSSD threshold
};
const char* to_string(MatchFailure f);

struct PatchMatch {
  MatchFailure failure = MatchFailure::none;
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();  // sub-pixel patch centre
  double nssd = 4.0;                                      // of the best window
  int windows_searched = 0;
  bool ok() const { return failure == MatchFailure::none; }
};

// Searches the n_sigma ellipse of `ellipse` (centre, covariance in px^2) for the patch.
PatchMatch search_ellipse(const cv::Mat& gray, const cv::Mat& patch, const ImageEllipse& ellipse,
                          const PatchOptions& opts = {});

// Searches the right image along the epipolar curve of the left pixel (depths min..max along
// the left ray, at joint angles q), within epipolar_half_width_px of it.
PatchMatch search_epipolar(const cv::Mat& right_gray, const cv::Mat& patch, const HeadModel& head,
                           const common::HeadAngles& q, const Eigen::Vector2d& left_px,
                           const PatchOptions& opts = {});

// Normalised SSD between two equally sized 8-bit patches (2 when either is flat).
double nssd(const cv::Mat& a, const cv::Mat& b);

}  // namespace vergence::vision
