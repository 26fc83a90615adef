#include "vergence/grid/gps_ekf.hpp"

#include <Eigen/Cholesky>

#include <cmath>

namespace vergence::grid {

Eigen::Vector3d BicycleModel::predict(const Eigen::Vector3d& s, const BicycleInput& u,
                                      double dt) const {
  const double omega = u.speed_mps * std::tan(u.steering_rad) / wheelbase_m;
  const double theta_mid = s(2) + 0.5 * omega * dt;
  return {s(0) + u.speed_mps * dt * std::cos(theta_mid),
          s(1) + u.speed_mps * dt * std::sin(theta_mid), wrap_angle(s(2) + omega * dt)};
}

Eigen::Matrix3d BicycleModel::jacobian_state(const Eigen::Vector3d& s, const BicycleInput& u,
                                             double dt) const {
  const double omega = u.speed_mps * std::tan(u.steering_rad) / wheelbase_m;
  const double theta_mid = s(2) + 0.5 * omega * dt;
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -u.speed_mps * dt * std::sin(theta_mid);
  F(1, 2) = u.speed_mps * dt * std::cos(theta_mid);
  return F;
}

Eigen::Matrix<double, 3, 2> BicycleModel::jacobian_input(const Eigen::Vector3d& s,
                                                         const BicycleInput& u, double dt) const {
  const double v = u.speed_mps;
  const double c = std::cos(u.steering_rad);
  const double omega = v * std::tan(u.steering_rad) / wheelbase_m;
  const double domega_dv = std::tan(u.steering_rad) / wheelbase_m;
  const double domega_ds = v / (wheelbase_m * c * c);
  const double theta_mid = s(2) + 0.5 * omega * dt;
  const double ct = std::cos(theta_mid);
  const double st = std::sin(theta_mid);
  Eigen::Matrix<double, 3, 2> G;
  G(0, 0) = dt * ct - v * dt * st * 0.5 * dt * domega_dv;
  G(0, 1) = -v * dt * st * 0.5 * dt * domega_ds;
  G(1, 0) = dt * st + v * dt * ct * 0.5 * dt * domega_dv;
  G(1, 1) = v * dt * ct * 0.5 * dt * domega_ds;
  G(2, 0) = dt * domega_dv;
  G(2, 1) = dt * domega_ds;
  return G;
}

BicycleInput BicycleModel::input_from_increment(const Pose2& inc, double dt_s) const {
  // The discrete model moves the vehicle by v·dt along the chord at the mid-step heading and
  // turns it by ω·dt, so the chord and the heading change invert it exactly.
  const double chord = std::hypot(inc.x, inc.y);
  const double dtheta = inc.theta;
  const double dir = inc.x >= 0.0 ? 1.0 : -1.0;  // reversing
  const double distance = dir * chord;
  BicycleInput u;
  u.speed_mps = dt_s > 0.0 ? distance / dt_s : 0.0;
  u.steering_rad = std::abs(distance) > 1e-9 ? std::atan(wheelbase_m * dtheta / distance) : 0.0;
  return u;
}

GpsEkf::GpsEkf(const Eigen::Vector3d& initial_state, const Eigen::Matrix3d& initial_cov,
               GpsEkfOptions options)
    : options_(options), x_(initial_state), P_(initial_cov) {}

void GpsEkf::predict(const BicycleInput& u, double dt_s) {
  const Eigen::Matrix3d F = options_.model.jacobian_state(x_, u, dt_s);
  const Eigen::Matrix<double, 3, 2> G = options_.model.jacobian_input(x_, u, dt_s);
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  M(0, 0) = options_.speed_sigma_mps * options_.speed_sigma_mps;
  M(1, 1) = options_.steering_sigma_rad * options_.steering_sigma_rad;
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Q(0, 0) = Q(1, 1) = options_.process_sigma_xy_m * options_.process_sigma_xy_m;
  Q(2, 2) = options_.process_sigma_theta_rad * options_.process_sigma_theta_rad;
  x_ = options_.model.predict(x_, u, dt_s);
  P_ = F * P_ * F.transpose() + G * M * G.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
}

void GpsEkf::predict_increment(const Pose2& increment, double dt_s) {
  predict(options_.model.input_from_increment(increment, dt_s), dt_s);
}

bool GpsEkf::update_gps(const Eigen::Vector2d& gps_xy, double* nis) {
  // H = [I₂ 0] (§II-B).
  Eigen::Matrix<double, 2, 3> H = Eigen::Matrix<double, 2, 3>::Zero();
  H(0, 0) = H(1, 1) = 1.0;
  const Eigen::Matrix2d R =
      Eigen::Matrix2d::Identity() * (options_.gps_sigma_m * options_.gps_sigma_m);
  const Eigen::Vector2d innovation = gps_xy - x_.head<2>();
  const Eigen::Matrix2d S = H * P_ * H.transpose() + R;
  const Eigen::LDLT<Eigen::Matrix2d> S_ldlt(S);
  const double d2 = innovation.dot(S_ldlt.solve(innovation));
  if (nis != nullptr) *nis = d2;
  if (!std::isfinite(d2) || (options_.gate_chi2 > 0.0 && d2 > options_.gate_chi2)) return false;
  const Eigen::Matrix<double, 3, 2> K =
      P_ * H.transpose() * S_ldlt.solve(Eigen::Matrix2d::Identity());
  x_ += K * innovation;
  x_(2) = wrap_angle(x_(2));
  // Joseph form keeps P symmetric and positive.
  const Eigen::Matrix3d I_KH = Eigen::Matrix3d::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  return true;
}

}  // namespace vergence::grid
