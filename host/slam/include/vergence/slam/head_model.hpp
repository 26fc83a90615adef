// Measurement models of point features (Davison & Murray 2002, §II: the idealised active head).
// The filter and the lookahead see only the PointMeasurementModel interface, so a new head (or
// a different sensor that measures three quantities of a 3D point) is a new class here.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "vergence/slam/types.hpp"

namespace vergence::slam {

/// A measurement prediction linearised at (pose, feature): h, dh/d(pose) and dh/d(feature).
struct MeasurementPrediction {
  Vec3 h = Vec3::Zero();
  Mat3 H_pose = Mat3::Zero();
  Mat3 H_feature = Mat3::Zero();
};

/// A new feature from a measurement through the inverse model: its position y = g(pose, z),
/// G_pose = dg/d(pose) and G_meas = dg/dz, which fill the new rows and columns of P.
struct FeatureInitialisation {
  Vec3 position = Vec3::Zero();
  Mat3 G_pose = Mat3::Zero();
  Mat3 G_meas = Mat3::Zero();
};

/// Why a feature is not expected to be measurable from a viewpoint: visibility bits, 0 = visible
/// (bit-flag constants, like headlink's axis_fault bits).
inline constexpr std::uint32_t kVisible = 0;
inline constexpr std::uint32_t kPanLimit = 1U << 0;
inline constexpr std::uint32_t kElevationLimit = 1U << 1;
/// Too close (vergence beyond the joint limit) or degenerate.
inline constexpr std::uint32_t kVergenceLimit = 1U << 2;
/// |h| / |h_init| outside [1/ratio, ratio].
inline constexpr std::uint32_t kLengthRatio = 1U << 3;
/// The angle between h and h_init above the limit.
inline constexpr std::uint32_t kViewingAngle = 1U << 4;

class PointMeasurementModel {
 public:
  virtual ~PointMeasurementModel() = default;

  /// Predicted measurement and its Jacobians.
  virtual MeasurementPrediction predict(const PoseVector& pose, const Vec3& feature) const = 0;
  /// Diagonal of the measurement noise R (constant, independent components).
  virtual Vec3 noise_variance() const = 0;
  /// z - h with angles wrapped.
  virtual Vec3 innovation(const Vec3& z, const Vec3& h) const = 0;
  /// Inverse model. Throws std::invalid_argument for a measurement it cannot invert.
  virtual FeatureInitialisation initialise(const PoseVector& pose, const Vec3& z) const = 0;
  /// The world-frame vector from the sensor to the feature (stored at initialisation for the
  /// visibility test).
  virtual Vec3 view_vector(const PoseVector& pose, const Vec3& feature) const = 0;
  /// Expected matchability from this viewpoint (visibility bits, 0 = visible). view_at_init
  /// is the view_vector() at initialisation, or nullptr if unknown (then only the joint limits
  /// are tested).
  virtual std::uint32_t visibility(const PoseVector& pose, const Vec3& feature,
                                   const Vec3* view_at_init) const = 0;
};

/// Constants of the idealised head. Defaults: SceneLib's Escher head
/// (SceneApp/ETLRobot/models_head_escher.h in SceneLib 1.0): I = 0.180 m, H = 1.305 m,
/// pan +-90 deg, elevation +-40 deg, vergence 45 deg, sigma_alpha = 0.002 rad,
/// sigma_e = 0.01 rad, sigma_gamma = 0.002 rad, length ratio 1.4 and viewing angle 45 deg.
struct HeadOptions {
  double interocular_m = 0.180;       ///< I, distance between the vergence axes
  double head_height_m = 1.305;       ///< H, height of the head centre above the ground
  double head_forward_m = 0.0;        ///< head centre ahead of the robot reference point
  double head_left_m = 0.0;           ///< head centre left of the robot reference point
  double sigma_pan_rad = 0.002;       ///< sigma_alpha
  double sigma_elevation_rad = 0.01;  ///< sigma_e
  double sigma_vergence_rad = 0.002;  ///< sigma_gamma
  double pan_limit_rad = 90.0 * std::numbers::pi / 180.0;        ///< |alpha| limit
  double elevation_limit_rad = 40.0 * std::numbers::pi / 180.0;  ///< |e| limit
  double vergence_limit_rad = 45.0 * std::numbers::pi / 180.0;   ///< gamma limit (near point)
  double max_length_ratio = 1.4;                                 ///< |h|/|h_init| in [1/r, r]
  double max_view_angle_rad = 45.0 * std::numbers::pi / 180.0;   ///< angle(h, h_init) limit
};

/// The idealised head (Davison & Murray 2002, §II): with h the vector from the head centre to
/// the feature in the robot frame (x left, y up, z forward),
///   alpha = atan2(h_x, h_z),  e = atan2(h_y, rho), rho = sqrt(h_x^2 + h_z^2),
///   gamma = atan(I / (2 |h|)).
class IdealisedHeadModel final : public PointMeasurementModel {
 public:
  /// Throws std::invalid_argument if an option is out of range (the message names it).
  explicit IdealisedHeadModel(HeadOptions options = {});

  const HeadOptions& options() const { return options_; }

  /// h in the robot frame and its Jacobians (also used by the tests).
  Vec3 head_vector(const PoseVector& pose, const Vec3& feature) const;

  MeasurementPrediction predict(const PoseVector& pose, const Vec3& feature) const override;
  Vec3 noise_variance() const override;
  Vec3 innovation(const Vec3& z, const Vec3& h) const override;
  FeatureInitialisation initialise(const PoseVector& pose, const Vec3& z) const override;
  Vec3 view_vector(const PoseVector& pose, const Vec3& feature) const override;
  std::uint32_t visibility(const PoseVector& pose, const Vec3& feature,
                           const Vec3* view_at_init) const override;

 private:
  Vec3 head_centre_world(const PoseVector& pose) const;
  HeadOptions options_;
};

}  // namespace vergence::slam
