// The EKF of Davison & Murray 2002, §II: state x = (robot (x, z, phi), feature_1 (X, Y, Z), ...)
// with the full covariance P, partitioned into the robot block P_rr, the robot-feature blocks
// P_ri and the feature-feature blocks P_ij. P is symmetric and only its upper triangle is
// stored and maintained. Prediction touches only P_rr and P_ri (O(N)); an (alpha, e, gamma)
// update is three sequential scalar updates (R is diagonal), each a rank-1 change of the upper
// triangle (O(N^2)), reading and writing half of P once.
//
// The filter knows no vehicle and no head: motion arrives as a MotionStep from a motion model,
// measurements through a PointMeasurementModel.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "vergence/slam/head_model.hpp"
#include "vergence/slam/types.hpp"

namespace vergence::slam {

/// How a feature entered the map.
enum class FeatureKind : std::uint8_t {
  estimated,  ///< initialised from a measurement (inverse model)
  prior,      ///< given position with a given world-frame covariance, uncorrelated with the rest
  known,      ///< known landmark: zero covariance, never moved by an update
};

/// Book-keeping of one feature (the map upkeep reads the counts).
struct FeatureRecord {
  FeatureId id = 0;
  FeatureKind kind = FeatureKind::estimated;
  /// World-frame vector from the sensor to the feature at initialisation (the visibility test
  /// compares the current viewpoint with it); empty when unknown.
  std::optional<Vec3> view_at_init;
  std::uint32_t attempts = 0;   ///< measurement attempts (searches made)
  std::uint32_t successes = 0;  ///< attempts that produced an accepted update
};

struct FilterOptions {
  /// Use the Joseph form (I - k h) P (I - k h)^T + r k k^T for each scalar update instead of
  /// P - u u^T / s. Default false: both keep P exactly symmetric here; Joseph costs ~1.5x.
  bool joseph_form = false;
  /// Reject a measurement whose squared Mahalanobis distance nu^T S^-1 nu exceeds gate_chi2.
  /// Default 11.345 = chi^2 quantile at 0.99 for 3 degrees of freedom. Set <= 0 to disable.
  double gate_chi2 = 11.345;
  /// Feature slots allocated up front (P grows by doubling past it). Default 64.
  std::size_t initial_feature_capacity = 64;
};

/// The predicted measurement of one feature with its innovation covariance S.
struct InnovationPrediction {
  MeasurementPrediction prediction;
  Mat3 S = Mat3::Zero();
};

struct UpdateResult {
  bool accepted = false;
  double nis = 0.0;  ///< nu^T S^-1 nu before the update
  Vec3 innovation = Vec3::Zero();
  Mat3 S = Mat3::Zero();
};

class Filter {
 public:
  /// Starts with the robot at pose with covariance pose_cov (symmetric PSD; zero is allowed:
  /// the paper starts the robot at the origin with no uncertainty). Throws std::invalid_argument
  /// for a non-finite or non-symmetric pose_cov.
  Filter(const PoseVector& pose, const Mat3& pose_cov, FilterOptions options = {});

  const FilterOptions& options() const { return options_; }

  // --- State access --------------------------------------------------------------------------
  PoseVector pose() const { return x_.head<3>(); }
  Mat3 pose_covariance() const { return covariance_block(0, 0); }
  std::size_t feature_count() const { return records_.size(); }
  /// Size of the state vector, 3 + 3 N.
  Eigen::Index state_size() const { return n_; }
  /// Features in state order.
  const std::vector<FeatureRecord>& features() const { return records_; }
  bool contains(FeatureId id) const { return slot_of_.contains(id); }
  /// Index of a feature in features() (throws std::out_of_range naming the id if absent).
  std::size_t slot(FeatureId id) const;
  const FeatureRecord& record(FeatureId id) const { return records_[slot(id)]; }
  Vec3 feature_position(FeatureId id) const;
  Mat3 feature_covariance(FeatureId id) const;
  /// P_ri, the robot-feature cross-covariance (rows robot, columns feature).
  Mat3 robot_feature_covariance(FeatureId id) const;
  /// Copies of the whole state and covariance (for tests, reports and the naive baseline).
  Eigen::VectorXd state() const { return x_.head(n_); }
  Eigen::MatrixXd covariance() const;
  /// One 3x3 block of P: block 0 is the robot, block k + 1 the feature in slot k.
  Mat3 covariance_block(std::size_t row_block, std::size_t col_block) const;

  // --- Map -----------------------------------------------------------------------------------
  /// Initialises a feature from a measurement z through the model's inverse (§II):
  /// y = g(x_r, z), P_yy = G_r P_rr G_r^T + G_z R G_z^T, P_y. = G_r P_r. . O(N).
  FeatureId add_feature(const PointMeasurementModel& model, const Vec3& z);
  /// A feature at a partly known position with a world-frame covariance (symmetric PSD).
  FeatureId add_prior_feature(const Vec3& position, const Mat3& covariance,
                              std::optional<Vec3> view_at_init = std::nullopt);
  /// A known landmark: zero covariance; updates move the robot, never the landmark.
  FeatureId add_known_feature(const Vec3& position,
                              std::optional<Vec3> view_at_init = std::nullopt);
  /// Deletes a feature by excising its rows and columns (marginalisation). O(N^2).
  void remove_feature(FeatureId id);

  // --- Filter --------------------------------------------------------------------------------
  /// x_r <- step.pose, P_rr <- F P_rr F^T + Q, P_ri <- F P_ri. O(N).
  void predict(const MotionStep& step);
  /// h, its Jacobians and S = H P H^T + R for one feature. O(1).
  InnovationPrediction predict_measurement(FeatureId id, const PointMeasurementModel& model) const;
  /// Visibility flags of a feature from the current pose (0 = visible).
  std::uint32_t visibility(FeatureId id, const PointMeasurementModel& model) const;
  /// Counts one attempt; gates on nu^T S^-1 nu; if accepted counts a success and applies the
  /// three sequential scalar updates. O(N^2).
  UpdateResult update(FeatureId id, const PointMeasurementModel& model, const Vec3& z);
  /// Counts an attempt that found no match (the vision search failed).
  void record_failed_attempt(FeatureId id);

 private:
  std::size_t capacity() const { return static_cast<std::size_t>(P_.rows()); }
  void reserve_state(Eigen::Index n_new);
  FeatureId append_feature(const Vec3& position, FeatureKind kind, std::optional<Vec3> view);
  Eigen::Index offset_of(std::size_t slot) const {
    return kRobotDim + kFeatureDim * static_cast<Eigen::Index>(slot);
  }
  void scalar_update(Eigen::Index offset, const Eigen::RowVector3d& h_pose,
                     const Eigen::RowVector3d& h_feature, double innovation, double r);

  FilterOptions options_;
  Eigen::VectorXd x_;  // capacity-sized; the first n_ entries are the state
  Eigen::MatrixXd P_;  // capacity x capacity; upper triangle of the top-left n_ x n_ block is P
  Eigen::VectorXd u_;  // work: P h
  Eigen::VectorXd w_;  // work: scaled gain
  Eigen::Index n_ = kRobotDim;
  std::vector<FeatureRecord> records_;
  std::unordered_map<FeatureId, std::size_t> slot_of_;
  FeatureId next_id_ = 1;
};

}  // namespace vergence::slam
