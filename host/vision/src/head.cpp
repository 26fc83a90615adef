#include "vergence/vision/head.hpp"

#include "vergence/common/read_file.hpp"

#include "matrix_io.hpp"

#include "vergence/vision/error.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace vergence::vision {

namespace {

Eigen::Isometry3d translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

Eigen::Isometry3d rot_y(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d rot_x(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

// Eye frame (x left, y up, z forward) <- camera frame (x right, y down, z forward).
Eigen::Isometry3d eye_from_camera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  return T;
}

common::HeadAngles add(const common::HeadAngles& q, const Eigen::Vector4d& d) {
  return {q.pan_rad + d[0], q.elevation_rad + d[1], q.vergence_left_rad + d[2],
          q.vergence_right_rad + d[3]};
}

// Normalised image coordinates of a robot-frame point in both cameras (4-vector).
Eigen::Vector4d centre_residual(const HeadGeometry& g, const common::HeadAngles& q,
                                const Eigen::Vector3d& p) {
  const CameraPoses poses = camera_poses(g, q);
  const Eigen::Vector3d l = poses.left.inverse() * p;
  const Eigen::Vector3d r = poses.right.inverse() * p;
  return {l.x() / l.z(), l.y() / l.z(), r.x() / r.z(), r.y() / r.z()};
}

}  // namespace

Eigen::Vector3d head_centre(const HeadGeometry& g) {
  return {0.0, g.head_height_m, 0.0};
}

CameraPoses camera_poses(const HeadGeometry& g, const common::HeadAngles& q) {
  const Eigen::Isometry3d pan =
      translation(head_centre(g) + g.pan_axis_offset_m) * rot_y(q.pan_rad);
  const Eigen::Isometry3d elev = pan * translation(g.elevation_offset_m) * rot_x(-q.elevation_rad);
  const Eigen::Vector3d half{g.interocular_m / 2.0, 0.0, 0.0};
  Eigen::Vector3d oc_right = g.optical_centre_offset_m;
  oc_right.x() = -oc_right.x();
  CameraPoses out;
  out.left = elev * translation(g.vergence_offset_m + half) * rot_y(-q.vergence_left_rad) *
             translation(g.optical_centre_offset_m) * eye_from_camera();
  out.right = elev * translation(g.vergence_offset_m - half) * rot_y(q.vergence_right_rad) *
              translation(oc_right) * eye_from_camera();
  return out;
}

// The same products as camera_poses, in the same order, kept link by link.
HeadLinkPoses head_link_poses(const HeadGeometry& g, const common::HeadAngles& q) {
  HeadLinkPoses out;
  out.pan = translation(head_centre(g) + g.pan_axis_offset_m) * rot_y(q.pan_rad);
  out.elevation = out.pan * translation(g.elevation_offset_m) * rot_x(-q.elevation_rad);
  const Eigen::Vector3d half{g.interocular_m / 2.0, 0.0, 0.0};
  Eigen::Vector3d oc_right = g.optical_centre_offset_m;
  oc_right.x() = -oc_right.x();
  out.left_vergence =
      out.elevation * translation(g.vergence_offset_m + half) * rot_y(-q.vergence_left_rad);
  out.right_vergence =
      out.elevation * translation(g.vergence_offset_m - half) * rot_y(q.vergence_right_rad);
  out.left_camera = out.left_vergence * translation(g.optical_centre_offset_m) * eye_from_camera();
  out.right_camera = out.right_vergence * translation(oc_right) * eye_from_camera();
  return out;
}

IdealAngles ideal_angles(const Eigen::Vector3d& h, double interocular_m) {
  IdealAngles a;
  a.pan_rad = std::atan2(h.x(), h.z());
  a.elevation_rad = std::atan2(h.y(), std::hypot(h.x(), h.z()));
  a.vergence_rad = std::atan(interocular_m / (2.0 * h.norm()));
  return a;
}

Eigen::Vector3d ideal_point(const IdealAngles& a, double interocular_m) {
  const double range = interocular_m / (2.0 * std::tan(a.vergence_rad));
  const double ce = std::cos(a.elevation_rad);
  return range * Eigen::Vector3d{ce * std::sin(a.pan_rad), std::sin(a.elevation_rad),
                                 ce * std::cos(a.pan_rad)};
}

common::HeadAngles fixate(const HeadGeometry& g, const Eigen::Vector3d& point_robot) {
  const IdealAngles a = ideal_angles(point_robot - head_centre(g), g.interocular_m);
  common::HeadAngles q{a.pan_rad, a.elevation_rad, a.vergence_rad, a.vergence_rad};
  // Gauss-Newton on the normalised image-centre residuals of both cameras.
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector4d r = centre_residual(g, q, point_robot);
    if (!r.allFinite()) break;
    if (r.norm() < 1e-12) break;
    Eigen::Matrix4d J;
    constexpr double kStep = 1e-7;
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector4d d = Eigen::Vector4d::Zero();
      d[j] = kStep;
      J.col(j) = (centre_residual(g, add(q, d), point_robot) - r) / kStep;
    }
    const Eigen::Vector4d step = J.colPivHouseholderQr().solve(-r);
    if (!step.allFinite()) break;
    q = add(q, step);
    if (step.norm() < 1e-13) break;
  }
  return q;
}

std::optional<Eigen::Vector3d> triangulate(const HeadModel& head, const common::HeadAngles& q,
                                           const Eigen::Vector2d& px_left,
                                           const Eigen::Vector2d& px_right) {
  const CameraPoses poses = camera_poses(head.geometry, q);
  const Eigen::Vector3d oL = poses.left.translation();
  const Eigen::Vector3d oR = poses.right.translation();
  const Eigen::Vector3d dL = poses.left.linear() * head.left.ray(px_left);
  const Eigen::Vector3d dR = poses.right.linear() * head.right.ray(px_right);
  const Eigen::Vector3d w0 = oL - oR;
  const double a = dL.dot(dL);
  const double b = dL.dot(dR);
  const double c = dR.dot(dR);
  const double d = dL.dot(w0);
  const double e = dR.dot(w0);
  const double den = a * c - b * b;
  if (!(den > 1e-14)) return std::nullopt;
  const double s = (b * e - c * d) / den;
  const double t = (a * e - b * d) / den;
  if (!(s > 0.0) || !(t > 0.0)) return std::nullopt;
  return 0.5 * ((oL + s * dL) + (oR + t * dR));
}

StereoProjection project(const HeadModel& head, const common::HeadAngles& q,
                         const Eigen::Vector3d& point_robot) {
  const CameraPoses poses = camera_poses(head.geometry, q);
  return {head.left.project(poses.left.inverse() * point_robot),
          head.right.project(poses.right.inverse() * point_robot)};
}

std::optional<IdealMeasurement> measure_ideal(const HeadModel& head, const common::HeadAngles& q,
                                              const Eigen::Vector2d& px_left,
                                              const Eigen::Vector2d& px_right,
                                              const MeasurementNoiseOptions& noise) {
  const Eigen::Vector3d centre = head_centre(head.geometry);
  const double I = head.geometry.interocular_m;
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  const auto f = [&](const Vec8& x) -> std::optional<Eigen::Vector3d> {
    const common::HeadAngles qq{x[4], x[5], x[6], x[7]};
    const auto p = triangulate(head, qq, {x[0], x[1]}, {x[2], x[3]});
    if (!p) return std::nullopt;
    return ideal_angles(*p - centre, I).vector();
  };
  Vec8 x0;
  x0 << px_left.x(), px_left.y(), px_right.x(), px_right.y(), q.pan_rad, q.elevation_rad,
      q.vergence_left_rad, q.vergence_right_rad;
  const auto p0 = triangulate(head, q, px_left, px_right);
  if (!p0) return std::nullopt;
  IdealMeasurement m;
  m.point_robot = *p0;
  m.angles = ideal_angles(*p0 - centre, I);
  // First-order propagation (central differences) of image and joint noise.
  Eigen::Matrix<double, 3, 8> J;
  for (int j = 0; j < 8; ++j) {
    const double step = j < 4 ? 0.05 : 1e-6;
    Vec8 xp = x0;
    Vec8 xm = x0;
    xp[j] += step;
    xm[j] -= step;
    const auto fp = f(xp);
    const auto fm = f(xm);
    if (!fp || !fm) return std::nullopt;
    Eigen::Vector3d diff = *fp - *fm;
    diff[0] = std::remainder(diff[0], 2.0 * M_PI);
    J.col(j) = diff / (2.0 * step);
  }
  Vec8 var;
  const double sp2 = noise.image_sigma_px * noise.image_sigma_px;
  const double sj2 = noise.joint_sigma_rad * noise.joint_sigma_rad;
  var << sp2, sp2, sp2, sp2, sj2, sj2, sj2, sj2;
  m.covariance = J * var.asDiagonal() * J.transpose();
  for (int i = 0; i < 3; ++i) {
    m.sigma_rad[i] = std::max(noise.min_sigma_rad, std::sqrt(std::max(0.0, m.covariance(i, i))));
  }
  return m;
}

std::optional<StereoEllipses> project_innovation(const HeadModel& head, const common::HeadAngles& q,
                                                 const IdealAngles& predicted,
                                                 const Eigen::Matrix3d& S) {
  const Eigen::Vector3d centre = head_centre(head.geometry);
  const double I = head.geometry.interocular_m;
  const auto proj = [&](const Eigen::Vector3d& a) -> std::optional<Eigen::Vector4d> {
    if (!(a[2] > 0.0)) return std::nullopt;
    const auto s = project(head, q, centre + ideal_point({a[0], a[1], a[2]}, I));
    if (!s.left || !s.right) return std::nullopt;
    return Eigen::Vector4d{s.left->x(), s.left->y(), s.right->x(), s.right->y()};
  };
  const Eigen::Vector3d a0 = predicted.vector();
  const auto c0 = proj(a0);
  if (!c0) return std::nullopt;
  Eigen::Matrix<double, 4, 3> J;
  for (int j = 0; j < 3; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(a0[j])) * (j == 2 ? 0.01 : 1.0);
    Eigen::Vector3d ap = a0;
    Eigen::Vector3d am = a0;
    ap[j] += step;
    am[j] -= step;
    const auto cp = proj(ap);
    const auto cm = proj(am);
    if (!cp || !cm) return std::nullopt;
    J.col(j) = (*cp - *cm) / (2.0 * step);
  }
  const Eigen::Matrix4d C = J * S * J.transpose();
  StereoEllipses e;
  e.left.centre_px = c0->head<2>();
  e.right.centre_px = c0->tail<2>();
  e.left.covariance_px2 = C.topLeftCorner<2, 2>();
  e.right.covariance_px2 = C.bottomRightCorner<2, 2>();
  return e;
}

ViewpointCheck check_viewpoint(const Eigen::Vector3d& view_original,
                               const Eigen::Vector3d& view_now, const ViewpointLimits& limits) {
  ViewpointCheck c;
  const double n0 = view_original.norm();
  const double n1 = view_now.norm();
  c.length_ratio = n0 > 0.0 ? n1 / n0 : 0.0;
  c.length_ok =
      c.length_ratio >= 1.0 / limits.max_length_ratio && c.length_ratio <= limits.max_length_ratio;
  const double cosang = (n0 > 0.0 && n1 > 0.0) ? view_original.dot(view_now) / (n0 * n1) : -1.0;
  c.angle_rad = std::acos(std::clamp(cosang, -1.0, 1.0));
  c.angle_ok = c.angle_rad <= limits.max_angle_rad;
  return c;
}

namespace {

double read_real(const cv::FileStorage& fs, const std::string& source, const std::string& key,
                 double fallback, bool required) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) {
    if (required) throw VisionError(source + ": missing key '" + key + "' (expected metres)");
    return fallback;
  }
  if (!n.isReal() && !n.isInt()) {
    throw VisionError(source + ": key '" + key + "' is not a number (expected metres)");
  }
  const double v = static_cast<double>(n);
  if (!std::isfinite(v)) throw VisionError(source + ": key '" + key + "' is not finite");
  return v;
}

Eigen::Vector3d read_vec3(const cv::FileStorage& fs, const std::string& source,
                          const std::string& key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || n.isNone()) return Eigen::Vector3d::Zero();
  if (!n.isSeq() || n.size() != 3) {
    throw VisionError(source + ": key '" + key + "' must be a sequence of 3 numbers [x, y, z]");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const cv::FileNode e = n[i];
    if (!e.isReal() && !e.isInt()) {
      throw VisionError(source + ": key '" + key + "' must be a sequence of 3 numbers [x, y, z]");
    }
    v[i] = static_cast<double>(e);
    if (!std::isfinite(v[i])) throw VisionError(source + ": key '" + key + "' is not finite");
  }
  return v;
}

}  // namespace

namespace {

HeadModel parse_head_model_unchecked(const std::string& text, const std::string& source) {
  const cv::FileStorage fs = open_filestorage_text(text, source);
  HeadModel h;
  h.geometry.interocular_m = read_real(fs, source, "interocular_m", 0.0, true);
  h.geometry.head_height_m = read_real(fs, source, "head_height_m", 0.0, true);
  if (!(h.geometry.interocular_m > 0.0)) {
    throw VisionError(source + ": key 'interocular_m' must be positive");
  }
  h.geometry.pan_axis_offset_m = read_vec3(fs, source, "pan_axis_offset_m");
  h.geometry.elevation_offset_m = read_vec3(fs, source, "elevation_offset_m");
  h.geometry.vergence_offset_m = read_vec3(fs, source, "vergence_offset_m");
  h.geometry.optical_centre_offset_m = read_vec3(fs, source, "optical_centre_offset_m");
  // The camera part has the same keys as a stereo calibration file (R and T are not needed:
  // the kinematics give the cameras' relative pose at every joint angle).
  const StereoModel sm = [&] {
    StereoModel m;
    const auto get_int = [&](const std::string& key) {
      const cv::FileNode n = fs[key];
      if (n.empty() || !n.isInt() || static_cast<int>(n) <= 0) {
        throw VisionError(source + ": key '" + key + "' missing or not a positive integer");
      }
      return static_cast<int>(n);
    };
    const cv::Size size{get_int("image_width"), get_int("image_height")};
    for (const std::string side : {"left", "right"}) {
      const cv::Mat k = read_matrix(fs, source, "camera_matrix_" + side, {{3, 3}}, "3x3");
      const cv::Mat d =
          read_matrix(fs, source, "dist_coeffs_" + side,
                      {{1, 4}, {4, 1}, {1, 5}, {5, 1}, {1, 8}, {8, 1}}, "1x4, 1x5 or 1x8");
      (side == "left" ? m.left : m.right) =
          camera_from_opencv(k, d, size, source + ": camera_matrix_" + side);
    }
    return m;
  }();
  h.left = sm.left;
  h.right = sm.right;
  return h;
}

}  // namespace

HeadModel parse_head_model(const std::string& text, const std::string& source) {
  return parse_filestorage(source, [&] { return parse_head_model_unchecked(text, source); });
}

HeadModel load_head_model(const std::string& path) {
  const common::FileText file = common::read_file_bounded(path, common::kMaxYamlFileBytes);
  if (!file.ok) throw VisionError(path + ": the head geometry file " + file.error);
  return parse_head_model(file.text, path);
}

}  // namespace vergence::vision
