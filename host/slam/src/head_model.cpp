#include "vergence/slam/head_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vergence::slam {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// Rotation of robot-frame vectors (x left, y up, z forward) into W for heading phi.
Mat3 robot_to_world(double phi) {
  const double s = std::sin(phi);
  const double c = std::cos(phi);
  Mat3 R;
  R << c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c;
  return R;
}

}  // namespace

IdealisedHeadModel::IdealisedHeadModel(HeadOptions options) : options_(options) {
  require(std::isfinite(options_.interocular_m) && options_.interocular_m > 0.0,
          "HeadOptions.interocular_m must be finite and > 0");
  require(std::isfinite(options_.head_height_m) && std::isfinite(options_.head_forward_m) &&
              std::isfinite(options_.head_left_m),
          "HeadOptions head position must be finite");
  require(options_.sigma_pan_rad > 0.0 && options_.sigma_elevation_rad > 0.0 &&
              options_.sigma_vergence_rad > 0.0,
          "HeadOptions sigma_* must be > 0 (the filter divides by the innovation variance)");
  require(options_.pan_limit_rad > 0.0 && options_.elevation_limit_rad > 0.0 &&
              options_.vergence_limit_rad > 0.0 &&
              options_.vergence_limit_rad < std::numbers::pi / 2,
          "HeadOptions joint limits must be > 0 (vergence below pi/2)");
  require(options_.max_length_ratio >= 1.0, "HeadOptions.max_length_ratio must be >= 1");
  require(options_.max_view_angle_rad > 0.0, "HeadOptions.max_view_angle_rad must be > 0");
}

Vec3 IdealisedHeadModel::head_centre_world(const PoseVector& pose) const {
  const Vec3 offset(options_.head_left_m, options_.head_height_m, options_.head_forward_m);
  return Vec3(pose(kPoseX), 0.0, pose(kPoseZ)) + robot_to_world(pose(kPosePhi)) * offset;
}

Vec3 IdealisedHeadModel::head_vector(const PoseVector& pose, const Vec3& feature) const {
  return robot_to_world(pose(kPosePhi)).transpose() * (feature - head_centre_world(pose));
}

Vec3 IdealisedHeadModel::view_vector(const PoseVector& pose, const Vec3& feature) const {
  return feature - head_centre_world(pose);
}

MeasurementPrediction IdealisedHeadModel::predict(const PoseVector& pose,
                                                  const Vec3& feature) const {
  const double phi = pose(kPosePhi);
  const double s = std::sin(phi);
  const double c = std::cos(phi);
  const Vec3 d(feature(0) - pose(kPoseX), feature(1) - options_.head_height_m,
               feature(2) - pose(kPoseZ));
  // h = R(phi)^T d - offset (components x left, y up, z forward).
  const Vec3 h(d(0) * c - d(2) * s - options_.head_left_m, d(1),
               d(0) * s + d(2) * c - options_.head_forward_m);

  // dh/d(feature) = R^T; dh/d(x, z) = -R^T columns; dh/dphi from differentiating R^T d.
  Mat3 dh_dy;
  dh_dy << c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c;
  Mat3 dh_dpose;
  dh_dpose << -c, s, -(h(2) + options_.head_forward_m), 0.0, 0.0, 0.0, -s, -c,
      h(0) + options_.head_left_m;

  const double rho2 = h(0) * h(0) + h(2) * h(2);
  const double rho = std::sqrt(rho2);
  const double r2 = rho2 + h(1) * h(1);
  const double r = std::sqrt(r2);
  const double I = options_.interocular_m;

  MeasurementPrediction out;
  out.h << std::atan2(h(0), h(2)), std::atan2(h(1), rho), std::atan(I / (2.0 * r));

  // d(alpha, e, gamma)/dh. Singular only on the head's vertical axis (rho = 0) or at r = 0;
  // the visibility test rejects both, and here they give large but finite numbers.
  const double rho2_safe = std::max(rho2, 1e-300);
  const double rho_safe = std::max(rho, 1e-150);
  const double r2_safe = std::max(r2, 1e-300);
  const double r_safe = std::max(r, 1e-150);
  Mat3 dm_dh;
  dm_dh.row(0) << h(2) / rho2_safe, 0.0, -h(0) / rho2_safe;
  dm_dh.row(1) << -h(1) * h(0) / (r2_safe * rho_safe), rho / r2_safe,
      -h(1) * h(2) / (r2_safe * rho_safe);
  const double dgamma_dr = -2.0 * I / (4.0 * r2 + I * I);
  dm_dh.row(2) = (dgamma_dr / r_safe) * h.transpose();

  out.H_feature = dm_dh * dh_dy;
  out.H_pose = dm_dh * dh_dpose;
  return out;
}

Vec3 IdealisedHeadModel::noise_variance() const {
  return {options_.sigma_pan_rad * options_.sigma_pan_rad,
          options_.sigma_elevation_rad * options_.sigma_elevation_rad,
          options_.sigma_vergence_rad * options_.sigma_vergence_rad};
}

Vec3 IdealisedHeadModel::innovation(const Vec3& z, const Vec3& h) const {
  return {wrap_angle(z(0) - h(0)), wrap_angle(z(1) - h(1)), z(2) - h(2)};
}

FeatureInitialisation IdealisedHeadModel::initialise(const PoseVector& pose, const Vec3& z) const {
  const double alpha = z(0);
  const double e = z(1);
  const double gamma = z(2);
  require(std::isfinite(alpha) && std::isfinite(e) && std::isfinite(gamma),
          "IdealisedHeadModel::initialise: measurement (alpha, e, gamma) must be finite");
  require(gamma > 0.0 && gamma < std::numbers::pi / 2.0,
          "IdealisedHeadModel::initialise: vergence gamma must be in (0, pi/2), got " +
              std::to_string(gamma));
  require(std::abs(e) < std::numbers::pi / 2.0,
          "IdealisedHeadModel::initialise: elevation must be in (-pi/2, pi/2), got " +
              std::to_string(e));
  const double I = options_.interocular_m;
  const double tg = std::tan(gamma);
  const double r = I / (2.0 * tg);
  const double dr_dgamma = -I / (2.0 * tg * tg) * (1.0 + tg * tg);
  const double sa = std::sin(alpha), ca = std::cos(alpha);
  const double se = std::sin(e), ce = std::cos(e);
  // Robot-frame head vector h(alpha, e, gamma) and its Jacobian.
  const Vec3 h(r * ce * sa, r * se, r * ce * ca);
  Mat3 dh_dz;
  dh_dz << r * ce * ca, -r * se * sa, dr_dgamma * ce * sa,  //
      0.0, r * ce, dr_dgamma * se,                          //
      -r * ce * sa, -r * se * ca, dr_dgamma * ce * ca;

  const double phi = pose(kPosePhi);
  const double s = std::sin(phi);
  const double c = std::cos(phi);
  const Mat3 R = robot_to_world(phi);
  // y = p + R (h + offset), with p = (x, 0, z).
  const Vec3 hr(h(0) + options_.head_left_m, h(1) + options_.head_height_m,
                h(2) + options_.head_forward_m);
  FeatureInitialisation out;
  out.position = Vec3(pose(kPoseX), 0.0, pose(kPoseZ)) + R * hr;
  out.G_meas = R * dh_dz;
  out.G_pose << 1.0, 0.0, -hr(0) * s + hr(2) * c,  //
      0.0, 0.0, 0.0,                               //
      0.0, 1.0, -hr(0) * c - hr(2) * s;
  return out;
}

std::uint32_t IdealisedHeadModel::visibility(const PoseVector& pose, const Vec3& feature,
                                             const Vec3* view_at_init) const {
  std::uint32_t flags = kVisible;
  const Vec3 h = head_vector(pose, feature);
  const double rho = std::hypot(h(0), h(2));
  const double r = h.norm();
  if (!(r > 0.0) || !(rho > 0.0)) return kPanLimit | kElevationLimit | kVergenceLimit;
  if (std::abs(std::atan2(h(0), h(2))) > options_.pan_limit_rad) flags |= kPanLimit;
  if (std::abs(std::atan2(h(1), rho)) > options_.elevation_limit_rad) flags |= kElevationLimit;
  if (std::atan(options_.interocular_m / (2.0 * r)) > options_.vergence_limit_rad) {
    flags |= kVergenceLimit;
  }
  if (view_at_init != nullptr) {
    // Expected matchability (§II, after SceneLib's models_head): the patch still looks like
    // it did at initialisation only from a similar distance and direction.
    const Vec3 v = view_vector(pose, feature);
    const double r0 = view_at_init->norm();
    if (r0 > 0.0) {
      const double ratio = v.norm() / r0;
      if (ratio > options_.max_length_ratio || ratio < 1.0 / options_.max_length_ratio) {
        flags |= kLengthRatio;
      }
      const double cos_angle = v.dot(*view_at_init) / (v.norm() * r0);
      if (std::acos(std::clamp(cos_angle, -1.0, 1.0)) > options_.max_view_angle_rad) {
        flags |= kViewingAngle;
      }
    }
  }
  return flags;
}

}  // namespace vergence::slam
