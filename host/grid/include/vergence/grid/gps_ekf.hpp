// Global localisation (§II-B): an EKF over the global pose (X, Y, θ) in the ROS 2D frame of the
// GPS (e.g. local ENU), predicted with the kinematic bicycle model driven by the corrected
// odometry of the local SLAM, and updated with GPS positions through H = [I₂ 0].
//
// Bicycle model (rear axle reference, wheelbase L, speed v, steering s; see the interfaces'
// frames): θ' = v tan(s) / L, X' = v cos θ, Y' = v sin θ. Discretised with the heading at the
// middle of the step (θm = θ + ω dt / 2), which is exact for straight lines and second-order
// accurate on arcs.
// input_from_increment inverts this discrete model exactly.
#pragma once

#include "vergence/grid/pose2.hpp"

#include <Eigen/Core>

namespace vergence::grid {

struct BicycleInput {
  double speed_mps = 0.0;
  double steering_rad = 0.0;
};

struct BicycleModel {
  double wheelbase_m = 2.5;

  Eigen::Vector3d predict(const Eigen::Vector3d& state, const BicycleInput& u, double dt_s) const;
  // ∂f/∂state and ∂f/∂(v, s).
  Eigen::Matrix3d jacobian_state(const Eigen::Vector3d& state, const BicycleInput& u,
                                 double dt_s) const;
  Eigen::Matrix<double, 3, 2> jacobian_input(const Eigen::Vector3d& state, const BicycleInput& u,
                                             double dt_s) const;
  // The input that moves the vehicle by a planar increment (its own frame) in dt: the distance
  // along the path and the steering of the arc.
  BicycleInput input_from_increment(const Pose2& increment, double dt_s) const;
};

struct GpsEkfOptions {
  BicycleModel model{};
  double speed_sigma_mps = 0.1;      // σ of the odometry speed
  double steering_sigma_rad = 0.02;  // σ of the steering
  double process_sigma_xy_m = 0.01;  // extra white noise per step (unmodelled slip)
  double process_sigma_theta_rad = 0.002;
  double gps_sigma_m = 7.0;  // σ of a GPS fix (the paper's degraded GPS: 7–8 m)
  double gate_chi2 = 13.8;   // NIS above this (χ²₂, 0.999) rejects a fix; <= 0: never
};

class GpsEkf {
 public:
  GpsEkf(const Eigen::Vector3d& initial_state, const Eigen::Matrix3d& initial_cov,
         GpsEkfOptions options = {});

  void predict(const BicycleInput& u, double dt_s);
  // Predicts with a corrected-odometry increment over dt_s.
  void predict_increment(const Pose2& increment, double dt_s);
  // Updates with a GPS position (X, Y); returns false if the fix was gated out. `nis` receives
  // the normalised innovation squared when non-null.
  bool update_gps(const Eigen::Vector2d& gps_xy, double* nis = nullptr);

  const Eigen::Vector3d& state() const { return x_; }
  const Eigen::Matrix3d& covariance() const { return P_; }
  Pose2 pose() const { return {x_(0), x_(1), x_(2)}; }

 private:
  GpsEkfOptions options_;
  Eigen::Vector3d x_;
  Eigen::Matrix3d P_;
};

}  // namespace vergence::grid
