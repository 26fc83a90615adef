#include "vergence/slam/selection.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vergence::slam {

double ellipsoid_volume(const Mat3& S, double n_sigma) {
  if (!S.allFinite()) throw std::invalid_argument("ellipsoid_volume: S must be finite");
  // lambda_1 lambda_2 lambda_3 = det S. The determinant of the symmetric 3x3 costs a few
  // multiplications where an eigen-decomposition costs ~1 us, and the lookahead evaluates this
  // for every feature of every candidate; round-off below zero counts as zero volume.
  const double det = S.determinant();
  return 4.0 / 3.0 * std::numbers::pi * n_sigma * n_sigma * n_sigma * std::sqrt(std::max(det, 0.0));
}

std::vector<FeatureScore> score_features(const Filter& filter, const PointMeasurementModel& model,
                                         const SelectionOptions& options) {
  std::vector<FeatureScore> scores;
  scores.reserve(filter.feature_count());
  for (const FeatureRecord& rec : filter.features()) {
    FeatureScore fs;
    fs.id = rec.id;
    fs.visibility = filter.visibility(rec.id, model);
    if (fs.visibility == kVisible) {
      fs.S = filter.predict_measurement(rec.id, model).S;
      fs.volume = ellipsoid_volume(fs.S, options.n_sigma);
    }
    scores.push_back(fs);
  }
  return scores;
}

std::optional<FeatureId> select_feature(const Filter& filter, const PointMeasurementModel& model,
                                        const SelectionOptions& options) {
  std::optional<FeatureId> best;
  double best_volume = -1.0;
  for (const FeatureScore& fs : score_features(filter, model, options)) {
    if (fs.visibility == kVisible && fs.volume > best_volume) {
      best = fs.id;
      best_volume = fs.volume;
    }
  }
  return best;
}

}  // namespace vergence::slam
