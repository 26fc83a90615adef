#include "vergence/vision/camera.hpp"

#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

#include "matrix_io.hpp"

#include "vergence/vision/error.hpp"

#include <yaml-cpp/yaml.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace vergence::vision {

cv::Matx33d CameraModel::camera_matrix() const {
  return {fx_px, 0.0, cx_px, 0.0, fy_px, cy_px, 0.0, 0.0, 1.0};
}

cv::Mat CameraModel::distortion_coeffs() const {
  cv::Mat d(1, 8, CV_64F);
  for (int i = 0; i < 8; ++i)
    d.at<double>(0, i) = distortion[static_cast<std::size_t>(i)];
  return d;
}

bool CameraModel::has_distortion() const {
  for (double k : distortion) {
    if (k != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d CameraModel::distort_normalised(const Eigen::Vector2d& xn) const {
  const double x = xn.x();
  const double y = xn.y();
  const auto& k = distortion;
  const double r2 = x * x + y * y;
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  const double num = 1.0 + k[0] * r2 + k[1] * r4 + k[4] * r6;
  const double den = 1.0 + k[5] * r2 + k[6] * r4 + k[7] * r6;
  const double radial = num / den;
  const double xd = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
  return {fx_px * xd + cx_px, fy_px * yd + cy_px};
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xd{(px.x() - cx_px) / fx_px, (px.y() - cy_px) / fy_px};
  if (!has_distortion()) return xd;
  // Fixed-point inversion as in OpenCV's undistortPoints, then two Newton-free polish steps
  // on the residual measured in pixels.
  Eigen::Vector2d x = xd;
  const auto& k = distortion;
  for (int it = 0; it < 20; ++it) {
    const double r2 = x.squaredNorm();
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double icdist =
        (1.0 + k[5] * r2 + k[6] * r4 + k[7] * r6) / (1.0 + k[0] * r2 + k[1] * r4 + k[4] * r6);
    const double dx = 2.0 * k[2] * x.x() * x.y() + k[3] * (r2 + 2.0 * x.x() * x.x());
    const double dy = k[2] * (r2 + 2.0 * x.y() * x.y()) + 2.0 * k[3] * x.x() * x.y();
    const Eigen::Vector2d next{(xd.x() - dx) * icdist, (xd.y() - dy) * icdist};
    if ((next - x).squaredNorm() < 1e-24) {
      x = next;
      break;
    }
    x = next;
  }
  return x;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_cam) const {
  if (p_cam.z() <= 1e-9) return std::nullopt;
  return distort_normalised({p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()});
}

Eigen::Vector3d CameraModel::ray(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xn = undistort_pixel(px);
  return Eigen::Vector3d{xn.x(), xn.y(), 1.0}.normalized();
}

bool CameraModel::contains(const Eigen::Vector2d& px, double margin_px) const {
  return px.x() >= margin_px && px.y() >= margin_px && px.x() <= width_px - 1 - margin_px &&
         px.y() <= height_px - 1 - margin_px;
}

namespace {

bool all_finite(const cv::Mat& m) {
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (!std::isfinite(m.at<double>(r, c))) return false;
    }
  }
  return true;
}

int read_positive_int(const cv::FileStorage& fs, const std::string& source,
                      const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || !node.isInt()) {
    throw VisionError(source + ": key '" + key + "' missing or not an integer (expected pixels)");
  }
  const int v = static_cast<int>(node);
  if (v <= 0 || v > 100000) {
    throw VisionError(source + ": key '" + key + "' = " + std::to_string(v) +
                      " (expected a positive image size in pixels)");
  }
  return v;
}

}  // namespace

namespace {

bool identifier_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool number_char(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
}

// A calibration or a head geometry file is a few matrices; an opencv-matrix nests two levels.
constexpr std::size_t kMaxFileStorageBytes = 1U << 20U;
constexpr int kMaxFileStorageDepth = 4;

void throw_vision_error(const common::yaml::Problem& p) {
  throw VisionError(p.message());
}

// The subset of YAML that OpenCV's FileStorage writes for these files, line by line: the
// "%YAML:1.0" header, "---", comments, "key: scalar", "key: !!opencv-matrix" with indented
// "rows/cols/dt/data" entries, and flow lists of numbers that may continue over lines. Anything
// else is refused before OpenCV's parser (which loops forever on some corrupt inputs) sees it.
void check_filestorage_subset(const std::string& text, const std::string& source) {
  int depth = 0;  // inside "[ ... ]"
  std::size_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto fail = [&](const std::string& why) {
      return VisionError(source + ":" + std::to_string(line_no) + ": " + why +
                         " (expected OpenCV FileStorage YAML as OpenCV writes it)");
    };
    std::size_t i = line.find_first_not_of(' ');
    if (i == std::string::npos) continue;  // blank
    if (line[i] == '#') continue;          // comment (any text)
    if (line_no == 1 && line.rfind("%YAML", 0) == 0) {
      if (line != "%YAML:1.0" && line != "%YAML 1.0") throw fail("bad header '" + line + "'");
      continue;
    }
    if (line == "---" && depth == 0) continue;
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)
        throw fail("a byte that is not printable ASCII");
    if (depth == 0) {
      const std::size_t key_start = i;
      while (i < line.size() && identifier_char(line[i]))
        ++i;
      if (i == key_start || i >= line.size() || line[i] != ':') throw fail("expected 'key: value'");
      ++i;
      while (i < line.size() && line[i] == ' ')
        ++i;
      if (i == line.size()) continue;  // "key:" opening a map (e.g. an opencv-matrix)
      const std::string value = line.substr(i);
      if (value == "!!opencv-matrix") continue;
      if (value.front() == '"') {
        if (value.size() < 2 || value.back() != '"' || value.find('"', 1) != value.size() - 1)
          throw fail("a quoted string must close on its line");
        continue;
      }
      if (value.front() == '[') {
        depth = 1;
        i += 1;
      } else {
        for (const char c : value)
          if (!identifier_char(c) && !number_char(c))
            throw fail("unexpected character '" + std::string(1, c) + "' in a value");
        continue;
      }
    }
    // Inside a flow list of numbers.
    for (; i < line.size(); ++i) {
      const char c = line[i];
      if (c == ']') {
        if (depth == 0) throw fail("']' without '['");
        depth = 0;
        if (line.find_first_not_of(' ', i + 1) != std::string::npos) throw fail("text after ']'");
        break;
      }
      if (!number_char(c) && c != ',' && c != ' ')
        throw fail("unexpected character '" + std::string(1, c) + "' in a list of numbers");
    }
  }
  if (depth != 0) throw VisionError(source + ": a list of numbers is not closed with ']'");
}

}  // namespace

cv::FileStorage open_filestorage_text(const std::string& text, const std::string& source) {
  // yaml-cpp cannot read OpenCV's "%YAML:1.0" directive: it is left out, its newline kept so that
  // every line keeps its number in the messages.
  const bool has_header = text.rfind("%YAML", 0) == 0;
  const std::string body = has_header ? text.substr(std::min(text.size(), text.find('\n'))) : text;
  // Bounded, valid YAML and a map of keys first (the common reader's checks and messages), then
  // the subset OpenCV writes: OpenCV's parser is never given anything else.
  const common::yaml::Reader r{source, throw_vision_error};
  const YAML::Node root = r.load(body, kMaxFileStorageBytes, kMaxFileStorageDepth,
                                 "a calibration or geometry file (OpenCV FileStorage YAML)");
  r.expect_map(root, "", "a map of keys (OpenCV FileStorage YAML)");
  check_filestorage_subset(text, source);
  cv::FileStorage fs;
  try {
    fs.open(has_header ? text : "%YAML:1.0\n" + text,
            cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw VisionError(source + ": not valid OpenCV FileStorage YAML (" + e.err + ")");
  } catch (const std::exception& e) {
    // OpenCV's parser lets std::length_error and std::bad_alloc out of hostile sizes.
    throw VisionError(source + ": not valid OpenCV FileStorage YAML (" + e.what() + ")");
  }
  if (!fs.isOpened()) throw VisionError(source + ": not valid OpenCV FileStorage YAML");
  return fs;
}

// Reads a matrix node and checks its shape; `shapes` lists the accepted (rows, cols).
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& source, const std::string& key,
                    std::initializer_list<std::pair<int, int>> shapes,
                    const std::string& expected) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) {
    throw VisionError(source + ": missing key '" + key + "' (expected " + expected + ")");
  }
  // Check the declared shape, element type and data length before OpenCV allocates anything:
  // a corrupt file must not make it reserve rows x cols x channels of memory (found by
  // fuzz_vision_calibration: huge rows/cols, non-integer rows, and "dt: 9999999d").
  const auto not_matrix = [&](const std::string& why) {
    return VisionError(source + ": key '" + key + "' is not an opencv-matrix: " + why +
                       " (expected " + expected + ")");
  };
  if (!node.isMap()) throw not_matrix("not a map with rows, cols, dt and data");
  if (!node["rows"].isInt() || !node["cols"].isInt())
    throw not_matrix("rows and cols must be integers");
  const int rows = static_cast<int>(node["rows"]);
  const int cols = static_cast<int>(node["cols"]);
  bool declared_ok = false;
  for (const auto& [r, c] : shapes)
    declared_ok = declared_ok || (rows == r && cols == c);
  if (!declared_ok) {
    throw VisionError(source + ": key '" + key + "' is " + std::to_string(rows) + "x" +
                      std::to_string(cols) + " (expected " + expected + ")");
  }
  const cv::FileNode dt = node["dt"];
  const std::string type = dt.isString() ? dt.string() : std::string{};
  if (type.size() != 1 || std::string{"ucwsifd"}.find(type) == std::string::npos)
    throw not_matrix("dt must be one element type (u, c, w, s, i, f or d)");
  const cv::FileNode data = node["data"];
  if (!data.isSeq() ||
      data.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))
    throw not_matrix("data must hold rows x cols numbers");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty() || m.channels() != 1) {
    throw VisionError(source + ": key '" + key + "' is not an opencv-matrix (expected " + expected +
                      ")");
  }
  bool ok = false;
  for (const auto& [r, c] : shapes)
    ok = ok || (m.rows == r && m.cols == c);
  if (!ok) {
    throw VisionError(source + ": key '" + key + "' is " + std::to_string(m.rows) + "x" +
                      std::to_string(m.cols) + " (expected " + expected + ")");
  }
  cv::Mat d;
  m.convertTo(d, CV_64F);
  if (!all_finite(d)) {
    throw VisionError(source + ": key '" + key + "' has a non-finite entry");
  }
  return d;
}

CameraModel camera_from_opencv(const cv::Mat& camera_matrix, const cv::Mat& dist_coeffs,
                               cv::Size image_size, const std::string& what) {
  if (camera_matrix.rows != 3 || camera_matrix.cols != 3) {
    throw VisionError(what + ": camera matrix must be 3x3");
  }
  cv::Mat k;
  camera_matrix.convertTo(k, CV_64F);
  if (!all_finite(k)) throw VisionError(what + ": camera matrix has a non-finite entry");
  CameraModel cam;
  cam.width_px = image_size.width;
  cam.height_px = image_size.height;
  cam.fx_px = k.at<double>(0, 0);
  cam.fy_px = k.at<double>(1, 1);
  cam.cx_px = k.at<double>(0, 2);
  cam.cy_px = k.at<double>(1, 2);
  if (!(cam.fx_px > 0.0) || !(cam.fy_px > 0.0) || !std::isfinite(cam.cx_px) ||
      !std::isfinite(cam.cy_px)) {
    throw VisionError(what + ": focal lengths must be positive and finite");
  }
  if (!dist_coeffs.empty()) {
    cv::Mat d;
    dist_coeffs.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    int n = d.cols;
    // OpenCV returns 12 or 14 coefficients when asked for the rational model; the thin-prism
    // and tilt terms are accepted only when they are zero (we do not model them).
    if ((n == 12 || n == 14) && cv::countNonZero(d.colRange(8, n)) == 0) n = 8;
    if (n != 4 && n != 5 && n != 8) {
      throw VisionError(what + ": " + std::to_string(n) +
                        " distortion coefficients (expected 4, 5 or 8; 12 or 14 only with the "
                        "thin-prism and tilt terms zero)");
    }
    for (int i = 0; i < n; ++i) {
      const double v = d.at<double>(0, i);
      if (!std::isfinite(v)) throw VisionError(what + ": non-finite distortion coefficient");
      cam.distortion[static_cast<std::size_t>(i)] = v;
    }
  }
  return cam;
}

void save_stereo_model(const std::string& path, const StereoModel& model) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw VisionError(path + ": cannot write (" + e.msg + ")");
  }
  if (!fs.isOpened()) throw VisionError(path + ": cannot open for writing");
  fs << "image_width" << model.left.width_px;
  fs << "image_height" << model.left.height_px;
  fs << "camera_matrix_left" << cv::Mat(model.left.camera_matrix());
  fs << "dist_coeffs_left" << model.left.distortion_coeffs();
  fs << "camera_matrix_right" << cv::Mat(model.right.camera_matrix());
  fs << "dist_coeffs_right" << model.right.distortion_coeffs();
  fs << "R" << cv::Mat(model.R);
  fs << "T" << cv::Mat(model.T);
  fs << "rms_px" << model.rms_px;
  fs.release();
}

namespace {

StereoModel parse_stereo_model_unchecked(const std::string& text, const std::string& source) {
  const cv::FileStorage fs = open_filestorage_text(text, source);
  StereoModel m;
  const cv::Size size{read_positive_int(fs, source, "image_width"),
                      read_positive_int(fs, source, "image_height")};
  const auto cam = [&](const std::string& side) {
    const cv::Mat k = read_matrix(fs, source, "camera_matrix_" + side, {{3, 3}}, "3x3");
    const cv::Mat d =
        read_matrix(fs, source, "dist_coeffs_" + side,
                    {{1, 4}, {4, 1}, {1, 5}, {5, 1}, {1, 8}, {8, 1}}, "1x4, 1x5 or 1x8");
    return camera_from_opencv(k, d, size, source + ": camera_matrix_" + side);
  };
  m.left = cam("left");
  m.right = cam("right");
  const cv::Mat r = read_matrix(fs, source, "R", {{3, 3}}, "a 3x3 rotation");
  const cv::Mat rtr = r.t() * r;
  if (cv::norm(rtr - cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) > 1e-4 || cv::determinant(r) < 0.0) {
    throw VisionError(source + ": key 'R' is not a rotation matrix (expected R^T R = I, det +1)");
  }
  m.R = cv::Matx33d(r);
  const cv::Mat t = read_matrix(fs, source, "T", {{3, 1}, {1, 3}}, "3x1, metres");
  m.T = cv::Vec3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  const cv::FileNode rms = fs["rms_px"];
  if (!rms.empty()) {
    if (!rms.isReal() && !rms.isInt()) {
      throw VisionError(source + ": key 'rms_px' is not a number");
    }
    m.rms_px = static_cast<double>(rms);
  }
  return m;
}

}  // namespace

StereoModel parse_stereo_model(const std::string& text, const std::string& source) {
  return parse_filestorage(source, [&] { return parse_stereo_model_unchecked(text, source); });
}

StereoModel load_stereo_model(const std::string& path) {
  const common::FileText file = common::read_file_bounded(path, common::kMaxYamlFileBytes);
  if (!file.ok) throw VisionError(path + ": the stereo calibration file " + file.error);
  return parse_stereo_model(file.text, path);
}

}  // namespace vergence::vision
