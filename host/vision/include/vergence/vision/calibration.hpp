// Chessboard stereo calibration (OpenCV's calibrateCamera + stereoCalibrate).
#pragma once

#include "vergence/vision/camera.hpp"

#include <string>
#include <vector>

namespace vergence::vision {

struct ChessboardSpec {
  int inner_cols = 9;  // inner corners per row
  int inner_rows = 6;  // inner corners per column
  double square_m = 0.025;
};

// "COLSxROWS" (e.g. "9x6") -> inner corner counts; throws VisionError on anything else.
ChessboardSpec parse_board(const std::string& text, double square_m);

// Files matching a glob (cv::glob), sorted; throws VisionError when none match.
std::vector<std::string> expand_glob(const std::string& pattern);

enum class CalibrationModel {
  // Each camera alone (k1 k2 p1 p2 k3, own focal lengths), then everything refined jointly.
  per_camera_then_joint,
  // The constraints of OpenCV's samples/cpp/stereo_calib.cpp: one focal length for both
  // cameras, fixed aspect ratio, no tangential distortion, rational model with k3..k5 fixed.
  opencv_sample,
};

struct StereoCalibrationResult {
  StereoModel model;         // model.rms_px: the stereo reprojection RMS
  double left_rms_px = 0.0;  // single-camera RMS before the joint refinement
  double right_rms_px = 0.0;
  // Per corner pair: distance of the left corner from its epipolar line plus that of the right
  // one, averaged over the corners (OpenCV stereo_calib's "average epipolar err").
  double mean_epipolar_error_px = 0.0;
  std::vector<std::string> used_left;  // pairs in which both boards were found
  std::vector<std::string> skipped;    // "left.jpg/right.jpg: why", one per pair not used
};

// Pairs images by position in the two lists. Throws VisionError when the lists differ in
// length, an image is missing or unreadable, the images differ in size, or fewer than
// `min_pairs` pairs show the whole board in both images.
StereoCalibrationResult calibrate_stereo(
    const std::vector<std::string>& left_images, const std::vector<std::string>& right_images,
    const ChessboardSpec& board, int min_pairs = 3,
    CalibrationModel model = CalibrationModel::per_camera_then_joint);

}  // namespace vergence::vision
