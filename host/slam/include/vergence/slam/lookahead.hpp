// Covariance lookahead for fixation planning (Davison & Murray 2002, §V-B: while the robot moves,
// should the head keep tracking its feature or saccade to another one?).
//
// It simulates predictions and measurements on the covariance only (the measurements are taken
// to equal their predictions, so the means of the features stay put and the robot follows the
// predicted poses). It never copies P: it keeps the joint covariance of the robot and a few
// "active" features (the ones that will be measured in the simulation), and for every other
// feature j only its cross-covariance with that active block and its own 3x3 block P_jj.
// Predictions and updates that involve only the active block leave that set of marginals closed,
// so the result is exactly what the full filter would give for S_j, at O(N) per step instead
// of O(N^2), and one reset() costs O(N) (copying 3x3 blocks).
//
// Typical use (score each candidate i for the next k steps):
//   Lookahead la;                       // keep one and reuse it: no allocation after warm-up
//   for (FeatureId i : candidates) {
//     FeatureId active[] = {i};
//     la.reset(filter, active);
//     for (const MotionStep& m : steps) { la.predict(m); la.update(i, head); }
//     double worst = la.max_volume(head, 3.0).volume;   // max V_S over visible features
//   }
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/types.hpp"

namespace vergence::slam {

class Lookahead {
 public:
  /// Features whose joint covariance with the robot is tracked in full.
  static constexpr int kMaxActive = 3;
  static constexpr int kActiveDim = kRobotDim + kFeatureDim * kMaxActive;

  struct Best {
    std::optional<FeatureId> id;  ///< none if no feature is visible
    double volume = 0.0;
  };

  /// Starts a simulation from the filter's current estimate with the given active features
  /// (at most kMaxActive, all in the map; throws std::invalid_argument otherwise). The filter
  /// must stay alive and unchanged while this lookahead is used.
  void reset(const Filter& filter, std::span<const FeatureId> active);

  /// Robot pose <- step.pose, P_rr <- F P_rr F^T + Q, robot rows of every cross block <- F (.).
  void predict(const MotionStep& step);
  /// A simulated (alpha, e, gamma) measurement of an active feature, as three sequential scalar
  /// updates linearised at the simulated pose. O(N).
  void update(FeatureId measured, const PointMeasurementModel& model);

  const PoseVector& pose() const { return pose_; }
  Mat3 pose_covariance() const { return A_.topLeftCorner<3, 3>(); }
  /// S_j = H P H^T + R of any feature of the map from the simulated state. O(1).
  Mat3 innovation_covariance(FeatureId id, const PointMeasurementModel& model) const;
  /// Visibility flags of a feature from the simulated pose.
  std::uint32_t visibility(FeatureId id, const PointMeasurementModel& model) const;
  /// The visible feature with the largest V_S from the simulated state (O(N)).
  Best max_volume(const PointMeasurementModel& model, double n_sigma) const;

 private:
  using ActiveMatrix = Eigen::Matrix<double, kActiveDim, kActiveDim>;
  using CrossMatrix = Eigen::Matrix<double, kActiveDim, kFeatureDim>;
  using ActiveVector = Eigen::Matrix<double, kActiveDim, 1>;

  // The 3x3 blocks of (robot, feature j) as the simulated covariance has them.
  struct Blocks {
    Mat3 Prj, Pjj;
  };
  Blocks blocks(std::size_t slot) const;
  int active_index(std::size_t slot) const { return active_of_slot_[slot]; }

  const Filter* filter_ = nullptr;
  PoseVector pose_ = PoseVector::Zero();
  int active_count_ = 0;
  std::array<std::size_t, kMaxActive> active_slots_{};
  std::vector<int> active_of_slot_;        // -1, or the index among the active features
  ActiveMatrix A_ = ActiveMatrix::Zero();  // rows/cols beyond 3 + 3 * active_count_ are zero
  std::vector<CrossMatrix> C_;             // Cov(active block, feature j) for inactive j
  std::vector<Mat3> Pjj_;                  // P_jj for inactive j
  std::vector<Vec3> u_;                    // work: C_j^T h
};

/// One option of the fixation decision (§V-B): keep measuring the fixated feature (lost = 0),
/// or saccade to another one, losing the measurements its saccade takes.
struct FixationOption {
  FeatureId feature = 0;
  int lost_measurements = 0;  ///< ceil(saccade duration / measurement interval)
};

struct FixationChoice {
  std::size_t option = 0;   ///< index into the options
  double max_volume = 0.0;  ///< the largest V_S of any visible feature at the horizon
};

/// §V-B: for each option, simulates `steps` (one per measurement interval; the horizon is the
/// largest loss plus one) with measurements of the option's feature once its saccade is over,
/// and picks the option after which the largest V_S of all visible features is lowest. Ties go
/// to the earlier option (list "stay" first). `work` is reused between calls. Throws
/// std::invalid_argument for no options. O(options x steps x N).
FixationChoice choose_fixation(const Filter& filter, const PointMeasurementModel& model,
                               std::span<const FixationOption> options,
                               std::span<const MotionStep> steps, Lookahead& work,
                               double n_sigma = 3.0);

}  // namespace vergence::slam
