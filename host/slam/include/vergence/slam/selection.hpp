// Feature scoring for active selection (Davison & Murray 2002, §V-A): the head measures the
// visible feature whose innovation covariance S has the largest volume V_S, the one about whose
// measurement the filter is least certain and hence the most informative.
#pragma once

#include <optional>
#include <vector>

#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/types.hpp"

namespace vergence::slam {

/// Volume of the ellipsoid nu^T S^-1 nu <= n_sigma^2 in measurement space:
///   V_S = (4/3) pi n_sigma^3 sqrt(lambda_1 lambda_2 lambda_3),
/// computed as sqrt(det S) = sqrt of the product of the eigenvalues of S (a round-off negative
/// determinant counts as zero). SceneLib leaves
/// the n_sigma factor out (commented); it does not change which feature is largest.
double ellipsoid_volume(const Mat3& S, double n_sigma);

struct SelectionOptions {
  /// Number of standard deviations of the ellipsoid. Default 3, SceneLib's NO_SIGMA (the
  /// search ellipses in the images use the same number).
  double n_sigma = 3.0;
};

struct FeatureScore {
  FeatureId id = 0;
  std::uint32_t visibility = kVisible;  ///< visibility bits (head_model.hpp), 0 = visible
  double volume = 0.0;                  ///< V_S (0 when not visible)
  Mat3 S = Mat3::Zero();
};

/// Scores every feature of the map from the current estimate, in state order. O(N).
std::vector<FeatureScore> score_features(const Filter& filter, const PointMeasurementModel& model,
                                         const SelectionOptions& options = {});

/// The visible feature with the largest V_S (§V-A), or none if no feature is visible.
std::optional<FeatureId> select_feature(const Filter& filter, const PointMeasurementModel& model,
                                        const SelectionOptions& options = {});

}  // namespace vergence::slam
