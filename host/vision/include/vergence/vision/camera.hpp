// Pinhole camera with OpenCV's distortion model, and the stereo calibration file.
//
// Camera frame: OpenCV's (x right, y down, z along the optical axis). Pixel (0, 0) is the
// centre of the top-left pixel. Distortion coefficients are OpenCV's (k1 k2 p1 p2 [k3
// [k4 k5 k6]]); 0, 4, 5 or 8 of them.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>

namespace vergence::vision {

struct CameraModel {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 500.0;
  double fy_px = 500.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  // OpenCV order k1 k2 p1 p2 k3 k4 k5 k6; unused ones are zero (rational part used only if
  // k4..k6 are non-zero).
  std::array<double, 8> distortion{};

  cv::Matx33d camera_matrix() const;
  // 1x8 CV_64F (OpenCV accepts 8 coefficients for every model).
  cv::Mat distortion_coeffs() const;
  bool has_distortion() const;

  // Normalised undistorted (x/z, y/z) -> distorted pixel.
  Eigen::Vector2d distort_normalised(const Eigen::Vector2d& xn) const;
  // Pixel -> normalised undistorted coordinates (iterative inversion of the model).
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& px) const;
  // A point in the camera frame -> pixel; nullopt when it is not in front of the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  // Pixel -> unit ray in the camera frame.
  Eigen::Vector3d ray(const Eigen::Vector2d& px) const;
  bool contains(const Eigen::Vector2d& px, double margin_px = 0.0) const;
};

// Builds a CameraModel from an OpenCV camera matrix and distortion vector, checking sizes.
// `what` names the source for errors ("calib.yaml: camera_matrix_left").
CameraModel camera_from_opencv(const cv::Mat& camera_matrix, const cv::Mat& dist_coeffs,
                               cv::Size image_size, const std::string& what);

// A calibrated stereo pair at the pose the calibration saw it in: a point X_left in the left
// camera frame is X_right = R * X_left + T in the right one (OpenCV's stereoCalibrate).
struct StereoModel {
  CameraModel left;
  CameraModel right;
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{-0.18, 0.0, 0.0};  // metres
  double rms_px = 0.0;           // reprojection RMS the calibration reported (0 = unknown)
};

// OpenCV FileStorage YAML with the keys
//   image_width, image_height, camera_matrix_left (3x3), dist_coeffs_left (1xN or Nx1,
//   N in {4,5,8}), camera_matrix_right, dist_coeffs_right, R (3x3 rotation), T (3x1, metres),
//   rms_px (optional).
void save_stereo_model(const std::string& path, const StereoModel& model);
StereoModel load_stereo_model(const std::string& path);
// The same from text already in memory; `source` names it in errors. Throws VisionError.
StereoModel parse_stereo_model(const std::string& text, const std::string& source);

}  // namespace vergence::vision
