// Motion models of the robot base (Davison & Murray 2002, §II: the vehicle model and its
// process noise). Each model turns a control into a MotionStep (predicted pose, F, Q); the
// filter only ever sees MotionSteps, so a new vehicle is a new model here, never a change to
// the filter (the SceneLib separation).
#pragma once

#include <Eigen/Core>

#include "vergence/slam/types.hpp"

namespace vergence::slam {

/// Bicycle model shared with the firmware odometry and the plant (see docs/slam.md):
/// rear drive wheel speed v, steering angle s, wheelbase L, reference point the rear axle:
///   phi' = v tan(s) / L,  x' = v sin(phi),  z' = v cos(phi).
/// Over a step of dt with v and s held constant the robot moves on a circular arc, which the
/// model integrates exactly.
struct BicycleOptions {
  /// Wheelbase L (m). Default: 0.5 m, a small indoor base; set it from config/robot.
  double wheelbase_m = 0.5;
  /// Standard deviation of the wheel speed: sigma_v = speed_noise_fraction * |v| +
  /// speed_noise_floor. Defaults (5 % and 0.005 m/s) are ours: Davison & Murray give no numbers we
  /// could verify.
  double speed_noise_fraction = 0.05;
  double speed_noise_floor_mps = 0.005;
  /// Standard deviation of the steering angle (rad). Default 0.02 rad (about 1.1 deg), ours.
  double steering_noise_rad = 0.02;
  /// Steering angles with |s| above this are refused (rad). Default 80 deg: tan(s) is finite.
  double max_steering_rad = 80.0 * std::numbers::pi / 180.0;
};

/// The control of the bicycle model over one step.
struct BicycleControl {
  double speed_mps = 0.0;     ///< rear wheel speed v, positive forward
  double steering_rad = 0.0;  ///< steering angle s, positive = left
  double dt_s = 0.0;          ///< duration of the step, >= 0
};

class BicycleMotionModel {
 public:
  /// Throws std::invalid_argument if an option is out of range (the message names it).
  explicit BicycleMotionModel(BicycleOptions options = {});

  const BicycleOptions& options() const { return options_; }

  /// The pose after the step (exact circular-arc integration).
  PoseVector apply(const PoseVector& pose, const BicycleControl& u) const;
  /// d(pose')/d(pose), 3x3.
  Mat3 jacobian_pose(const PoseVector& pose, const BicycleControl& u) const;
  /// d(pose')/d(v, s), 3x2.
  Eigen::Matrix<double, 3, 2> jacobian_control(const PoseVector& pose,
                                               const BicycleControl& u) const;
  /// Control noise U = diag(sigma_v^2, sigma_s^2) for this control.
  Eigen::Matrix2d control_noise(const BicycleControl& u) const;
  /// Everything the filter needs: pose', F and Q = G U G^T. Throws std::invalid_argument for a
  /// non-finite control, dt < 0 or |s| > max_steering_rad.
  MotionStep step(const PoseVector& pose, const BicycleControl& u) const;

 private:
  void check(const BicycleControl& u) const;
  BicycleOptions options_;
};

/// Odometry increment as the head controller reports it, expressed in the robot frame at the
/// start of the step: forward and leftward displacement of the reference point and the change
/// of heading. increment_between() turns two cumulative odometry poses into one.
struct OdometryIncrement {
  double forward_m = 0.0;
  double left_m = 0.0;
  double dphi_rad = 0.0;
};

/// The increment that takes odometry pose a to odometry pose b (both (x, z, phi) in the
/// odometry frame), expressed in a's robot frame.
OdometryIncrement increment_between(const PoseVector& a, const PoseVector& b);

struct OdometryOptions {
  /// Standard deviation of each translation component: fraction of the distance travelled plus
  /// a floor. Defaults (5 %, 1 mm) are ours, matched to the bicycle defaults.
  double translation_noise_fraction = 0.05;
  double translation_noise_floor_m = 0.001;
  /// Standard deviation of dphi: fraction of |dphi|, plus rad per metre travelled, plus a floor.
  double rotation_noise_fraction = 0.05;
  double rotation_noise_per_m_rad = 0.02;
  double rotation_noise_floor_rad = 0.001;
};

/// pose' = pose (+) increment:  x' = x + f sin(phi) + l cos(phi),
///                              z' = z + f cos(phi) - l sin(phi),  phi' = phi + dphi.
class OdometryMotionModel {
 public:
  explicit OdometryMotionModel(OdometryOptions options = {});

  const OdometryOptions& options() const { return options_; }

  PoseVector apply(const PoseVector& pose, const OdometryIncrement& u) const;
  Mat3 jacobian_pose(const PoseVector& pose, const OdometryIncrement& u) const;
  /// d(pose')/d(forward, left, dphi).
  Mat3 jacobian_control(const PoseVector& pose, const OdometryIncrement& u) const;
  /// Diagonal noise of (forward, left, dphi) for this increment.
  Mat3 control_noise(const OdometryIncrement& u) const;
  /// Throws std::invalid_argument for a non-finite increment.
  MotionStep step(const PoseVector& pose, const OdometryIncrement& u) const;

 private:
  OdometryOptions options_;
};

}  // namespace vergence::slam
