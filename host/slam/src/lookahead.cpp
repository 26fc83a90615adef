#include "vergence/slam/lookahead.hpp"

#include <stdexcept>
#include <string>

#include "vergence/slam/selection.hpp"

namespace vergence::slam {

void Lookahead::reset(const Filter& filter, std::span<const FeatureId> active) {
  if (active.size() > static_cast<std::size_t>(kMaxActive)) {
    throw std::invalid_argument("Lookahead::reset: at most " + std::to_string(kMaxActive) +
                                " active features, got " + std::to_string(active.size()));
  }
  filter_ = &filter;
  pose_ = filter.pose();
  const std::size_t n_features = filter.feature_count();
  active_of_slot_.assign(n_features, -1);
  active_count_ = 0;
  for (FeatureId id : active) {
    if (!filter.contains(id)) {
      throw std::invalid_argument("Lookahead::reset: active feature " + std::to_string(id) +
                                  " is not in the map");
    }
    const std::size_t s = filter.slot(id);
    if (active_of_slot_[s] >= 0) continue;  // listed twice
    active_of_slot_[s] = active_count_;
    active_slots_[static_cast<std::size_t>(active_count_)] = s;
    ++active_count_;
  }
  // Block index (0 = robot, 1 + slot = feature) of each 3-row group of the active block.
  std::array<std::size_t, 1 + kMaxActive> group{};
  group[0] = 0;
  for (int a = 0; a < active_count_; ++a) {
    group[static_cast<std::size_t>(a + 1)] = 1 + active_slots_[static_cast<std::size_t>(a)];
  }
  const int groups = 1 + active_count_;
  A_.setZero();
  for (int a = 0; a < groups; ++a) {
    for (int b = 0; b < groups; ++b) {
      A_.block<3, 3>(3 * a, 3 * b) = filter.covariance_block(group[static_cast<std::size_t>(a)],
                                                             group[static_cast<std::size_t>(b)]);
    }
  }
  C_.resize(n_features);
  Pjj_.resize(n_features);
  u_.resize(n_features);
  for (std::size_t j = 0; j < n_features; ++j) {
    if (active_of_slot_[j] >= 0) continue;
    CrossMatrix& C = C_[j];
    C.setZero();
    for (int a = 0; a < groups; ++a) {
      C.block<3, 3>(3 * a, 0) = filter.covariance_block(group[static_cast<std::size_t>(a)], 1 + j);
    }
    Pjj_[j] = filter.covariance_block(1 + j, 1 + j);
  }
}

void Lookahead::predict(const MotionStep& step) {
  if (filter_ == nullptr) throw std::logic_error("Lookahead::predict before reset");
  pose_ = step.pose;
  pose_(kPosePhi) = wrap_angle(pose_(kPosePhi));
  // Robot rows of everything: A_r. <- F A_r., then A_rr <- F A_rr F^T + Q.
  // After the first two lines the robot block holds (F P_rr)^T = P_rr F^T.
  A_.topRows<3>() = (step.F * A_.topRows<3>()).eval();
  A_.leftCols<3>() = A_.topRows<3>().transpose().eval();
  const Mat3 Prr = step.F * A_.topLeftCorner<3, 3>() + step.Q;
  A_.topLeftCorner<3, 3>() = 0.5 * (Prr + Prr.transpose());
  for (std::size_t j = 0; j < C_.size(); ++j) {
    if (active_of_slot_[j] >= 0) continue;
    C_[j].topRows<3>() = (step.F * C_[j].topRows<3>()).eval();
  }
}

void Lookahead::update(FeatureId measured, const PointMeasurementModel& model) {
  if (filter_ == nullptr) throw std::logic_error("Lookahead::update before reset");
  const std::size_t s = filter_->slot(measured);
  const int a = active_index(s);
  if (a < 0) {
    throw std::invalid_argument("Lookahead::update: feature " + std::to_string(measured) +
                                " was not made active in reset()");
  }
  const MeasurementPrediction mp = model.predict(pose_, filter_->feature_position(measured));
  const Vec3 r = model.noise_variance();
  const int fo = kRobotDim + kFeatureDim * a;
  for (int k = 0; k < kMeasurementDim; ++k) {
    ActiveVector h = ActiveVector::Zero();
    h.head<3>() = mp.H_pose.row(k).transpose();
    h.segment<3>(fo) = mp.H_feature.row(k).transpose();
    const ActiveVector uA = A_ * h;
    const double sk = h.dot(uA) + r(k);
    if (!(sk > 0.0)) throw std::runtime_error("Lookahead::update: innovation variance <= 0");
    const double inv = 1.0 / sk;
    const ActiveVector vA = uA * std::sqrt(inv);
    for (std::size_t j = 0; j < C_.size(); ++j) {
      if (active_of_slot_[j] >= 0) continue;
      const Vec3 uj = C_[j].transpose() * h;
      C_[j].noalias() -= (uA * inv) * uj.transpose();
      const Vec3 vj = uj * std::sqrt(inv);
      Pjj_[j].noalias() -= vj * vj.transpose();
    }
    A_.noalias() -= vA * vA.transpose();
  }
}

Lookahead::Blocks Lookahead::blocks(std::size_t slot) const {
  const int a = active_index(slot);
  if (a >= 0) {
    const int fo = kRobotDim + kFeatureDim * a;
    return {A_.block<3, 3>(0, fo), A_.block<3, 3>(fo, fo)};
  }
  return {C_[slot].topRows<3>(), Pjj_[slot]};
}

Mat3 Lookahead::innovation_covariance(FeatureId id, const PointMeasurementModel& model) const {
  if (filter_ == nullptr) throw std::logic_error("Lookahead::innovation_covariance before reset");
  const std::size_t s = filter_->slot(id);
  const MeasurementPrediction mp = model.predict(pose_, filter_->feature_position(id));
  const Blocks b = blocks(s);
  const Mat3 cross = mp.H_pose * b.Prj * mp.H_feature.transpose();
  Mat3 S = mp.H_pose * A_.topLeftCorner<3, 3>() * mp.H_pose.transpose() + cross +
           cross.transpose() + mp.H_feature * b.Pjj * mp.H_feature.transpose();
  S = (0.5 * (S + S.transpose())).eval();
  S.diagonal() += model.noise_variance();
  return S;
}

std::uint32_t Lookahead::visibility(FeatureId id, const PointMeasurementModel& model) const {
  if (filter_ == nullptr) throw std::logic_error("Lookahead::visibility before reset");
  const FeatureRecord& rec = filter_->record(id);
  return model.visibility(pose_, filter_->feature_position(id),
                          rec.view_at_init ? &*rec.view_at_init : nullptr);
}

Lookahead::Best Lookahead::max_volume(const PointMeasurementModel& model, double n_sigma) const {
  if (filter_ == nullptr) throw std::logic_error("Lookahead::max_volume before reset");
  Best best;
  for (const FeatureRecord& rec : filter_->features()) {
    if (visibility(rec.id, model) != kVisible) continue;
    const double v = ellipsoid_volume(innovation_covariance(rec.id, model), n_sigma);
    if (!best.id || v > best.volume) {
      best.id = rec.id;
      best.volume = v;
    }
  }
  return best;
}

FixationChoice choose_fixation(const Filter& filter, const PointMeasurementModel& model,
                               std::span<const FixationOption> options,
                               std::span<const MotionStep> steps, Lookahead& work, double n_sigma) {
  if (options.empty()) throw std::invalid_argument{"choose_fixation: no options"};
  FixationChoice best;
  for (std::size_t i = 0; i < options.size(); ++i) {
    const FeatureId active[] = {options[i].feature};
    work.reset(filter, active);
    for (std::size_t k = 0; k < steps.size(); ++k) {
      work.predict(steps[k]);
      if (static_cast<int>(k) >= options[i].lost_measurements) work.update(active[0], model);
    }
    const double v = work.max_volume(model, n_sigma).volume;
    if (i == 0 || v < best.max_volume) best = {i, v};
  }
  return best;
}

}  // namespace vergence::slam
