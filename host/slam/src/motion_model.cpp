#include "vergence/slam/motion_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vergence::slam {
namespace {

// Arc factors of a turn through theta: a = sin(theta)/theta, b = (1 - cos(theta))/theta, so a
// step of length d on the arc moves d*a forward and d*b to the left of the starting frame.
// Near theta = 0 the Taylor series replaces the quotients (relative error < 1e-16 there).
struct ArcFactors {
  double a, b, da, db;  // values and derivatives d/dtheta
};

ArcFactors arc_factors(double theta) {
  if (std::abs(theta) < 1e-3) {
    const double t2 = theta * theta;
    return {1.0 - t2 / 6.0 + t2 * t2 / 120.0, theta * (0.5 - t2 / 24.0 + t2 * t2 / 720.0),
            theta * (-1.0 / 3.0 + t2 / 30.0), 0.5 - t2 / 8.0 + t2 * t2 / 144.0};
  }
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  const double t2 = theta * theta;
  return {s / theta, (1.0 - c) / theta, (theta * c - s) / t2, (theta * s - (1.0 - c)) / t2};
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// Rotation of a robot-frame displacement (forward f, left l) into W (x, z).
Eigen::Vector2d to_world(double phi, double f, double l) {
  const double s = std::sin(phi);
  const double c = std::cos(phi);
  return {f * s + l * c, f * c - l * s};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Bicycle

BicycleMotionModel::BicycleMotionModel(BicycleOptions options) : options_(options) {
  require(std::isfinite(options_.wheelbase_m) && options_.wheelbase_m > 0.0,
          "BicycleOptions.wheelbase_m must be finite and > 0");
  require(options_.speed_noise_fraction >= 0.0 && options_.speed_noise_floor_mps >= 0.0 &&
              options_.steering_noise_rad >= 0.0,
          "BicycleOptions noise terms must be >= 0");
  require(options_.max_steering_rad > 0.0 && options_.max_steering_rad < std::numbers::pi / 2.0,
          "BicycleOptions.max_steering_rad must be in (0, pi/2)");
}

void BicycleMotionModel::check(const BicycleControl& u) const {
  require(std::isfinite(u.speed_mps) && std::isfinite(u.steering_rad) && std::isfinite(u.dt_s),
          "BicycleControl: speed_mps, steering_rad and dt_s must be finite");
  require(u.dt_s >= 0.0, "BicycleControl.dt_s must be >= 0, got " + std::to_string(u.dt_s));
  require(std::abs(u.steering_rad) <= options_.max_steering_rad,
          "BicycleControl.steering_rad " + std::to_string(u.steering_rad) +
              " exceeds max_steering_rad " + std::to_string(options_.max_steering_rad));
}

PoseVector BicycleMotionModel::apply(const PoseVector& pose, const BicycleControl& u) const {
  const double d = u.speed_mps * u.dt_s;
  const double theta = d * std::tan(u.steering_rad) / options_.wheelbase_m;
  const ArcFactors k = arc_factors(theta);
  const Eigen::Vector2d dxz = to_world(pose(kPosePhi), d * k.a, d * k.b);
  return {pose(kPoseX) + dxz(0), pose(kPoseZ) + dxz(1), wrap_angle(pose(kPosePhi) + theta)};
}

Mat3 BicycleMotionModel::jacobian_pose(const PoseVector& pose, const BicycleControl& u) const {
  const double d = u.speed_mps * u.dt_s;
  const double theta = d * std::tan(u.steering_rad) / options_.wheelbase_m;
  const ArcFactors k = arc_factors(theta);
  const Eigen::Vector2d dxz = to_world(pose(kPosePhi), d * k.a, d * k.b);
  Mat3 F = Mat3::Identity();
  F(kPoseX, kPosePhi) = dxz(1);   // d(dx)/dphi = dz
  F(kPoseZ, kPosePhi) = -dxz(0);  // d(dz)/dphi = -dx
  return F;
}

Eigen::Matrix<double, 3, 2> BicycleMotionModel::jacobian_control(const PoseVector& pose,
                                                                 const BicycleControl& u) const {
  const double L = options_.wheelbase_m;
  const double t = std::tan(u.steering_rad);
  const double sec2 = 1.0 + t * t;
  const double d = u.speed_mps * u.dt_s;
  const double theta = d * t / L;
  const ArcFactors k = arc_factors(theta);
  const double dtheta_dv = u.dt_s * t / L;
  const double dtheta_ds = d * sec2 / L;
  // forward = d a(theta), left = d b(theta)
  const double dfwd_dv = u.dt_s * k.a + d * k.da * dtheta_dv;
  const double dleft_dv = u.dt_s * k.b + d * k.db * dtheta_dv;
  const double dfwd_ds = d * k.da * dtheta_ds;
  const double dleft_ds = d * k.db * dtheta_ds;
  const Eigen::Vector2d col_v = to_world(pose(kPosePhi), dfwd_dv, dleft_dv);
  const Eigen::Vector2d col_s = to_world(pose(kPosePhi), dfwd_ds, dleft_ds);
  Eigen::Matrix<double, 3, 2> G;
  G << col_v(0), col_s(0), col_v(1), col_s(1), dtheta_dv, dtheta_ds;
  return G;
}

Eigen::Matrix2d BicycleMotionModel::control_noise(const BicycleControl& u) const {
  const double sigma_v =
      options_.speed_noise_fraction * std::abs(u.speed_mps) + options_.speed_noise_floor_mps;
  Eigen::Matrix2d U = Eigen::Matrix2d::Zero();
  U(0, 0) = sigma_v * sigma_v;
  U(1, 1) = options_.steering_noise_rad * options_.steering_noise_rad;
  return U;
}

MotionStep BicycleMotionModel::step(const PoseVector& pose, const BicycleControl& u) const {
  check(u);
  MotionStep out;
  out.pose = apply(pose, u);
  out.F = jacobian_pose(pose, u);
  const Eigen::Matrix<double, 3, 2> G = jacobian_control(pose, u);
  out.Q = G * control_noise(u) * G.transpose();
  out.Q = 0.5 * (out.Q + out.Q.transpose()).eval();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Odometry increments

OdometryIncrement increment_between(const PoseVector& a, const PoseVector& b) {
  const double dx = b(kPoseX) - a(kPoseX);
  const double dz = b(kPoseZ) - a(kPoseZ);
  const double s = std::sin(a(kPosePhi));
  const double c = std::cos(a(kPosePhi));
  // Inverse of to_world(): forward = (dx, dz) . (sin, cos), left = (dx, dz) . (cos, -sin).
  return {dx * s + dz * c, dx * c - dz * s, wrap_angle(b(kPosePhi) - a(kPosePhi))};
}

OdometryMotionModel::OdometryMotionModel(OdometryOptions options) : options_(options) {
  require(options_.translation_noise_fraction >= 0.0 && options_.translation_noise_floor_m >= 0.0 &&
              options_.rotation_noise_fraction >= 0.0 && options_.rotation_noise_per_m_rad >= 0.0 &&
              options_.rotation_noise_floor_rad >= 0.0,
          "OdometryOptions noise terms must be >= 0");
}

PoseVector OdometryMotionModel::apply(const PoseVector& pose, const OdometryIncrement& u) const {
  const Eigen::Vector2d dxz = to_world(pose(kPosePhi), u.forward_m, u.left_m);
  return {pose(kPoseX) + dxz(0), pose(kPoseZ) + dxz(1), wrap_angle(pose(kPosePhi) + u.dphi_rad)};
}

Mat3 OdometryMotionModel::jacobian_pose(const PoseVector& pose, const OdometryIncrement& u) const {
  const Eigen::Vector2d dxz = to_world(pose(kPosePhi), u.forward_m, u.left_m);
  Mat3 F = Mat3::Identity();
  F(kPoseX, kPosePhi) = dxz(1);
  F(kPoseZ, kPosePhi) = -dxz(0);
  return F;
}

Mat3 OdometryMotionModel::jacobian_control(const PoseVector& pose,
                                           const OdometryIncrement& /*u*/) const {
  const double s = std::sin(pose(kPosePhi));
  const double c = std::cos(pose(kPosePhi));
  Mat3 G;
  G << s, c, 0.0, c, -s, 0.0, 0.0, 0.0, 1.0;
  return G;
}

Mat3 OdometryMotionModel::control_noise(const OdometryIncrement& u) const {
  const double dist = std::hypot(u.forward_m, u.left_m);
  const double sigma_t =
      options_.translation_noise_fraction * dist + options_.translation_noise_floor_m;
  const double sigma_r = options_.rotation_noise_fraction * std::abs(u.dphi_rad) +
                         options_.rotation_noise_per_m_rad * dist +
                         options_.rotation_noise_floor_rad;
  return Eigen::Vector3d(sigma_t * sigma_t, sigma_t * sigma_t, sigma_r * sigma_r).asDiagonal();
}

MotionStep OdometryMotionModel::step(const PoseVector& pose, const OdometryIncrement& u) const {
  require(std::isfinite(u.forward_m) && std::isfinite(u.left_m) && std::isfinite(u.dphi_rad),
          "OdometryIncrement: forward_m, left_m and dphi_rad must be finite");
  MotionStep out;
  out.pose = apply(pose, u);
  out.F = jacobian_pose(pose, u);
  const Mat3 G = jacobian_control(pose, u);
  out.Q = G * control_noise(u) * G.transpose();
  out.Q = 0.5 * (out.Q + out.Q.transpose()).eval();
  return out;
}

}  // namespace vergence::slam
