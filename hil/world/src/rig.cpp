#include "vergence/world/rig.hpp"

#include "vergence/plant/read_file.hpp"
#include "vergence/world/error.hpp"

#include <opencv2/core.hpp>

#include <cmath>

namespace vergence::world {

namespace {

Eigen::Isometry3d tr(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

Eigen::Isometry3d rot(double a, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, axis).toRotationMatrix();
  return T;
}

Eigen::Isometry3d flip() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  return T;
}

Eigen::Isometry3d elevation_frame(const HeadRig& r, const RigJoints& q) {
  return tr(Eigen::Vector3d(0.0, r.head_height_m, 0.0) + r.pan_axis_offset_m) *
         rot(q.pan_rad, Eigen::Vector3d::UnitY()) * tr(r.elevation_offset_m) *
         rot(-q.elevation_rad, Eigen::Vector3d::UnitX());
}

}  // namespace

Eigen::Isometry3d GroundPose::transform() const {
  return tr({x_m, 0.0, z_m}) * rot(heading_rad, Eigen::Vector3d::UnitY());
}

Eigen::Isometry3d HeadRig::left_in_robot(const RigJoints& q) const {
  return elevation_frame(*this, q) *
         tr(vergence_offset_m + Eigen::Vector3d(interocular_m / 2.0, 0.0, 0.0)) *
         rot(-q.vergence_left_rad, Eigen::Vector3d::UnitY()) * tr(optical_centre_offset_m) * flip();
}

Eigen::Isometry3d HeadRig::right_in_robot(const RigJoints& q) const {
  Eigen::Vector3d oc = optical_centre_offset_m;
  oc.x() = -oc.x();
  return elevation_frame(*this, q) *
         tr(vergence_offset_m - Eigen::Vector3d(interocular_m / 2.0, 0.0, 0.0)) *
         rot(q.vergence_right_rad, Eigen::Vector3d::UnitY()) * tr(oc) * flip();
}

HeadRig load_head_rig(const std::string& path) {
  // A FIFO or a device would block or exhaust FileStorage; refuse them before it opens the path.
  if (const plant::FileText file = plant::read_file_bounded(path, plant::kMaxYamlFileBytes);
      !file.ok) {
    throw WorldError(path + ": the head geometry file " + file.error);
  }
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw WorldError(path + ": not valid OpenCV FileStorage YAML (" + e.err + ")");
  }
  if (!fs.isOpened()) throw WorldError(path + ": cannot open the head geometry file");
  const auto real = [&](const std::string& key, bool required, double fallback) {
    const cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) {
      if (required) throw WorldError(path + ": missing key '" + key + "' (expected a number)");
      return fallback;
    }
    if (!n.isReal() && !n.isInt())
      throw WorldError(path + ": key '" + key + "': expected a number");
    return static_cast<double>(n);
  };
  const auto vec = [&](const std::string& key) {
    const cv::FileNode n = fs[key];
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (n.empty() || n.isNone()) return v;
    if (!n.isSeq() || n.size() != 3) {
      throw WorldError(path + ": key '" + key + "': expected [x, y, z] in metres");
    }
    for (int i = 0; i < 3; ++i)
      v[i] = static_cast<double>(n[i]);
    return v;
  };
  HeadRig r;
  r.interocular_m = real("interocular_m", true, 0.0);
  r.head_height_m = real("head_height_m", true, 0.0);
  r.pan_axis_offset_m = vec("pan_axis_offset_m");
  r.elevation_offset_m = vec("elevation_offset_m");
  r.vergence_offset_m = vec("vergence_offset_m");
  r.optical_centre_offset_m = vec("optical_centre_offset_m");
  const int w = static_cast<int>(real("image_width", true, 0.0));
  const int h = static_cast<int>(real("image_height", true, 0.0));
  if (w <= 0 || h <= 0) throw WorldError(path + ": image_width/image_height must be positive");
  for (const std::string side : {"left", "right"}) {
    cv::Mat k;
    cv::Mat d;
    try {
      fs["camera_matrix_" + side] >> k;
      fs["dist_coeffs_" + side] >> d;
    } catch (const cv::Exception&) {
      k.release();
    }
    if (k.rows != 3 || k.cols != 3 || k.channels() != 1) {
      throw WorldError(path + ": key 'camera_matrix_" + side + "': expected a 3x3 opencv-matrix");
    }
    k.convertTo(k, CV_64F);
    Intrinsics in;
    in.width_px = w;
    in.height_px = h;
    in.fx_px = k.at<double>(0, 0);
    in.fy_px = k.at<double>(1, 1);
    in.cx_px = k.at<double>(0, 2);
    in.cy_px = k.at<double>(1, 2);
    if (!(in.fx_px > 0.0) || !(in.fy_px > 0.0)) {
      throw WorldError(path + ": key 'camera_matrix_" + side + "': focal lengths must be > 0");
    }
    if (!d.empty()) {
      d.convertTo(d, CV_64F);
      d = d.reshape(1, 1);
      if (d.cols >= 1) in.k1 = d.at<double>(0, 0);
      if (d.cols >= 2) in.k2 = d.at<double>(0, 1);
    }
    (side == "left" ? r.left : r.right) = in;
  }
  return r;
}

}  // namespace vergence::world
