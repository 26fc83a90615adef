#include "vergence/vision/calibration.hpp"

#include "vergence/vision/error.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace vergence::vision {

ChessboardSpec parse_board(const std::string& text, double square_m) {
  // COLSxROWS, each 1 to 3 digits (no std::regex: GCC 12 warns inside it under sanitizers).
  const auto x = text.find('x');
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 3 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const std::string cols = x == std::string::npos ? "" : text.substr(0, x);
  const std::string rows = x == std::string::npos ? "" : text.substr(x + 1);
  if (!digits(cols) || !digits(rows)) {
    throw VisionError("board '" + text + "': expected COLSxROWS inner corners, e.g. 9x6");
  }
  ChessboardSpec b;
  b.inner_cols = std::stoi(cols);
  b.inner_rows = std::stoi(rows);
  if (b.inner_cols < 2 || b.inner_rows < 2) {
    throw VisionError("board '" + text + "': needs at least 2x2 inner corners");
  }
  if (!(square_m > 0.0) || !std::isfinite(square_m)) {
    throw VisionError("square size " + std::to_string(square_m) +
                      " m: expected a positive length in metres");
  }
  b.square_m = square_m;
  return b;
}

std::vector<std::string> expand_glob(const std::string& pattern) {
  std::vector<cv::String> found;
  try {
    cv::glob(pattern, found, false);
  } catch (const cv::Exception&) {
    found.clear();
  }
  std::vector<std::string> out(found.begin(), found.end());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw VisionError("'" + pattern + "': no file matches");
  return out;
}

namespace {

cv::Mat read_gray(const std::string& path) {
  if (!std::filesystem::exists(path)) throw VisionError(path + ": no such image");
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw VisionError(path + ": cannot read as an image");
  return img;
}

bool find_corners(const cv::Mat& gray, const ChessboardSpec& board,
                  std::vector<cv::Point2f>& corners) {
  const cv::Size size(board.inner_cols, board.inner_rows);
  if (!cv::findChessboardCorners(gray, size, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

}  // namespace

StereoCalibrationResult calibrate_stereo(const std::vector<std::string>& left_images,
                                         const std::vector<std::string>& right_images,
                                         const ChessboardSpec& board, int min_pairs,
                                         CalibrationModel model) {
  if (left_images.size() != right_images.size()) {
    throw VisionError(std::to_string(left_images.size()) + " left images but " +
                      std::to_string(right_images.size()) +
                      " right images: the lists must pair up");
  }
  StereoCalibrationResult out;
  std::vector<std::vector<cv::Point2f>> left_pts;
  std::vector<std::vector<cv::Point2f>> right_pts;
  cv::Size image_size;
  for (std::size_t i = 0; i < left_images.size(); ++i) {
    const cv::Mat l = read_gray(left_images[i]);
    const cv::Mat r = read_gray(right_images[i]);
    if (image_size.empty()) image_size = l.size();
    if (l.size() != image_size || r.size() != image_size) {
      throw VisionError(left_images[i] + " / " + right_images[i] + ": image size " +
                        std::to_string(l.cols) + "x" + std::to_string(l.rows) + " / " +
                        std::to_string(r.cols) + "x" + std::to_string(r.rows) + " (expected " +
                        std::to_string(image_size.width) + "x" + std::to_string(image_size.height) +
                        " like the first pair)");
    }
    std::vector<cv::Point2f> cl;
    std::vector<cv::Point2f> cr;
    const bool fl = find_corners(l, board, cl);
    const bool fr = fl && find_corners(r, board, cr);
    if (!fl || !fr) {
      out.skipped.push_back(left_images[i] + "/" + right_images[i] + ": board not found in the " +
                            (fl ? "right" : "left") + " image");
      continue;
    }
    left_pts.push_back(std::move(cl));
    right_pts.push_back(std::move(cr));
    out.used_left.push_back(left_images[i]);
  }
  if (static_cast<int>(left_pts.size()) < min_pairs) {
    throw VisionError("the " + std::to_string(board.inner_cols) + "x" +
                      std::to_string(board.inner_rows) + " board was found in both images of " +
                      std::to_string(left_pts.size()) + " pairs (need at least " +
                      std::to_string(min_pairs) + "); check --board (inner corners)");
  }
  std::vector<cv::Point3f> grid;
  for (int y = 0; y < board.inner_rows; ++y) {
    for (int x = 0; x < board.inner_cols; ++x) {
      grid.emplace_back(static_cast<float>(x * board.square_m),
                        static_cast<float>(y * board.square_m), 0.0f);
    }
  }
  const std::vector<std::vector<cv::Point3f>> object(left_pts.size(), grid);
  cv::Mat K1;
  cv::Mat D1;
  cv::Mat K2;
  cv::Mat D2;
  cv::Mat R;
  cv::Mat T;
  cv::Mat E;
  cv::Mat F;
  double rms = 0.0;
  if (model == CalibrationModel::per_camera_then_joint) {
    std::vector<cv::Mat> rv;
    std::vector<cv::Mat> tv;
    out.left_rms_px = cv::calibrateCamera(object, left_pts, image_size, K1, D1, rv, tv);
    out.right_rms_px = cv::calibrateCamera(object, right_pts, image_size, K2, D2, rv, tv);
    rms = cv::stereoCalibrate(
        object, left_pts, right_pts, K1, D1, K2, D2, image_size, R, T, E, F,
        cv::CALIB_USE_INTRINSIC_GUESS,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6));
  } else {
    K1 = cv::initCameraMatrix2D(object, left_pts, image_size, 0);
    K2 = cv::initCameraMatrix2D(object, right_pts, image_size, 0);
    rms = cv::stereoCalibrate(
        object, left_pts, right_pts, K1, D1, K2, D2, image_size, R, T, E, F,
        cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS |
            cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 |
            cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-5));
  }
  out.model.left = camera_from_opencv(K1, D1, image_size, "calibration: left camera");
  out.model.right = camera_from_opencv(K2, D2, image_size, "calibration: right camera");
  out.model.R = cv::Matx33d(R);
  out.model.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  out.model.rms_px = rms;
  // Distances of each corner pair from each other's epipolar lines (undistorted), summed per
  // pair and averaged, as OpenCV's stereo_calib sample reports it.
  double err = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < left_pts.size(); ++i) {
    std::vector<cv::Point2f> ul;
    std::vector<cv::Point2f> ur;
    cv::undistortPoints(left_pts[i], ul, K1, D1, cv::noArray(), K1);
    cv::undistortPoints(right_pts[i], ur, K2, D2, cv::noArray(), K2);
    std::vector<cv::Vec3f> ll;
    std::vector<cv::Vec3f> lr;
    cv::computeCorrespondEpilines(ul, 1, F, ll);
    cv::computeCorrespondEpilines(ur, 2, F, lr);
    for (std::size_t j = 0; j < ul.size(); ++j) {
      const float el = std::abs(ul[j].x * lr[j][0] + ul[j].y * lr[j][1] + lr[j][2]);
      const float er = std::abs(ur[j].x * ll[j][0] + ur[j].y * ll[j][1] + ll[j][2]);
      err += static_cast<double>(el) + static_cast<double>(er);
      ++count;
    }
  }
  out.mean_epipolar_error_px = count > 0 ? err / static_cast<double>(count) : 0.0;
  return out;
}

}  // namespace vergence::vision
