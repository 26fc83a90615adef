#include "vergence/slam/filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vergence::slam {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

bool symmetric_psd_ish(const Mat3& m) {
  if (!m.allFinite()) return false;
  if (((m - m.transpose()).cwiseAbs().maxCoeff()) >
      1e-12 * std::max(1.0, m.cwiseAbs().maxCoeff())) {
    return false;
  }
  return m.diagonal().minCoeff() >= 0.0;
}

}  // namespace

Filter::Filter(const PoseVector& pose, const Mat3& pose_cov, FilterOptions options)
    : options_(options) {
  require(pose.allFinite(), "Filter: initial pose must be finite");
  require(symmetric_psd_ish(pose_cov),
          "Filter: initial pose covariance must be finite, symmetric, with a diagonal >= 0");
  const auto cap = static_cast<Eigen::Index>(
      kRobotDim + kFeatureDim * std::max<std::size_t>(1, options_.initial_feature_capacity));
  x_ = Eigen::VectorXd::Zero(cap);
  P_ = Eigen::MatrixXd::Zero(cap, cap);
  u_ = Eigen::VectorXd::Zero(cap);
  w_ = Eigen::VectorXd::Zero(cap);
  x_.head<3>() = pose;
  x_(kPosePhi) = wrap_angle(pose(kPosePhi));
  P_.topLeftCorner<3, 3>() = 0.5 * (pose_cov + pose_cov.transpose());
}

std::size_t Filter::slot(FeatureId id) const {
  const auto it = slot_of_.find(id);
  if (it == slot_of_.end()) {
    throw std::out_of_range("slam::Filter: no feature with id " + std::to_string(id));
  }
  return it->second;
}

Vec3 Filter::feature_position(FeatureId id) const {
  return x_.segment<3>(offset_of(slot(id)));
}

Mat3 Filter::covariance_block(std::size_t row_block, std::size_t col_block) const {
  const std::size_t blocks = 1 + records_.size();
  if (row_block >= blocks || col_block >= blocks) {
    throw std::out_of_range("slam::Filter::covariance_block: block (" + std::to_string(row_block) +
                            ", " + std::to_string(col_block) + ") outside " +
                            std::to_string(blocks) + " blocks");
  }
  const auto i = static_cast<Eigen::Index>(3 * row_block);
  const auto j = static_cast<Eigen::Index>(3 * col_block);
  if (i < j) return P_.block<3, 3>(i, j);
  if (i > j) return P_.block<3, 3>(j, i).transpose();
  return P_.block<3, 3>(i, i).selfadjointView<Eigen::Upper>();
}

Eigen::MatrixXd Filter::covariance() const {
  Eigen::MatrixXd P = P_.topLeftCorner(n_, n_).selfadjointView<Eigen::Upper>();
  return P;
}

Mat3 Filter::feature_covariance(FeatureId id) const {
  const std::size_t b = 1 + slot(id);
  return covariance_block(b, b);
}

Mat3 Filter::robot_feature_covariance(FeatureId id) const {
  return P_.block<3, 3>(0, offset_of(slot(id)));
}

void Filter::reserve_state(Eigen::Index n_new) {
  if (n_new <= P_.rows()) return;
  const Eigen::Index cap = std::max<Eigen::Index>(n_new, 2 * P_.rows());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(cap, cap);
  P.topLeftCorner(n_, n_) = P_.topLeftCorner(n_, n_);
  P_.swap(P);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cap);
  x.head(n_) = x_.head(n_);
  x_.swap(x);
  u_ = Eigen::VectorXd::Zero(cap);
  w_ = Eigen::VectorXd::Zero(cap);
}

FeatureId Filter::append_feature(const Vec3& position, FeatureKind kind, std::optional<Vec3> view) {
  reserve_state(n_ + kFeatureDim);
  const Eigen::Index o = n_;
  x_.segment<3>(o) = position;
  // New rows and columns start at zero; the caller fills them.
  P_.block(o, 0, kFeatureDim, n_ + kFeatureDim).setZero();
  P_.block(0, o, n_ + kFeatureDim, kFeatureDim).setZero();
  n_ += kFeatureDim;
  FeatureRecord rec;
  rec.id = next_id_++;
  rec.kind = kind;
  rec.view_at_init = view;
  slot_of_.emplace(rec.id, records_.size());
  records_.push_back(rec);
  return rec.id;
}

FeatureId Filter::add_feature(const PointMeasurementModel& model, const Vec3& z) {
  const PoseVector pose = x_.head<3>();
  const FeatureInitialisation init = model.initialise(pose, z);
  require(init.position.allFinite() && init.G_pose.allFinite() && init.G_meas.allFinite(),
          "Filter::add_feature: the inverse model gave a non-finite feature");
  const Eigen::Index n_old = n_;
  const FeatureId id =
      append_feature(init.position, FeatureKind::estimated, model.view_vector(pose, init.position));
  const Eigen::Index o = n_old;
  // The new feature against everything that was there: P_.y = P_.r G_r^T (§II). In the upper
  // triangle that is the column block above the new diagonal block; P_.r is P_rr for the robot
  // rows and the transposed robot rows P_r. for the feature rows.
  const Mat3 Prr = covariance_block(0, 0);
  P_.block<3, 3>(0, o) = Prr * init.G_pose.transpose();
  P_.block(3, o, n_old - 3, kFeatureDim).noalias() =
      P_.block(0, 3, 3, n_old - 3).transpose() * init.G_pose.transpose();
  const Mat3 R = model.noise_variance().asDiagonal();
  const Mat3 Pyy =
      init.G_pose * Prr * init.G_pose.transpose() + init.G_meas * R * init.G_meas.transpose();
  P_.block<3, 3>(o, o) = 0.5 * (Pyy + Pyy.transpose());
  return id;
}

FeatureId Filter::add_prior_feature(const Vec3& position, const Mat3& covariance,
                                    std::optional<Vec3> view_at_init) {
  require(position.allFinite(), "Filter::add_prior_feature: position must be finite");
  require(symmetric_psd_ish(covariance),
          "Filter::add_prior_feature: covariance must be finite, symmetric, diagonal >= 0");
  const Eigen::Index o = n_;
  const FeatureId id = append_feature(position, FeatureKind::prior, view_at_init);
  P_.block<3, 3>(o, o) = 0.5 * (covariance + covariance.transpose());
  return id;
}

FeatureId Filter::add_known_feature(const Vec3& position, std::optional<Vec3> view_at_init) {
  require(position.allFinite(), "Filter::add_known_feature: position must be finite");
  return append_feature(position, FeatureKind::known, view_at_init);
}

void Filter::remove_feature(FeatureId id) {
  const std::size_t s = slot(id);
  const Eigen::Index o = offset_of(s);
  const Eigen::Index tail = n_ - o - kFeatureDim;
  // Shift the columns after the feature left, then the rows up (column by column, in order,
  // so no source is overwritten before it is read).
  for (Eigen::Index j = o; j < o + tail; ++j) {
    P_.col(j).head(n_) = P_.col(j + kFeatureDim).head(n_);
  }
  const Eigen::Index n_new = n_ - kFeatureDim;
  for (Eigen::Index j = 0; j < n_new; ++j) {
    for (Eigen::Index i = o; i < o + tail; ++i)
      P_(i, j) = P_(i + kFeatureDim, j);
  }
  for (Eigen::Index i = o; i < o + tail; ++i)
    x_(i) = x_(i + kFeatureDim);
  // Leave the freed storage zeroed, as append_feature expects nothing of it but tidiness.
  P_.block(n_new, 0, kFeatureDim, n_).setZero();
  P_.block(0, n_new, n_, kFeatureDim).setZero();
  x_.segment<3>(n_new).setZero();
  n_ = n_new;
  records_.erase(records_.begin() + static_cast<std::ptrdiff_t>(s));
  slot_of_.erase(id);
  for (std::size_t k = s; k < records_.size(); ++k)
    slot_of_[records_[k].id] = k;
}

void Filter::predict(const MotionStep& step) {
  require(step.pose.allFinite() && step.F.allFinite() && step.Q.allFinite(),
          "Filter::predict: the motion step must be finite");
  x_.head<3>() = step.pose;
  x_(kPosePhi) = wrap_angle(step.pose(kPosePhi));
  // P_rr <- F P_rr F^T + Q (symmetrised), P_ri <- F P_ri: the robot rows of the upper triangle.
  const Mat3 Prr = step.F * covariance_block(0, 0) * step.F.transpose() + step.Q;
  P_.topLeftCorner<3, 3>() = 0.5 * (Prr + Prr.transpose());
  for (Eigen::Index j = kRobotDim; j < n_; ++j) {
    const Vec3 c = step.F * P_.block<3, 1>(0, j);
    P_.block<3, 1>(0, j) = c;
  }
}

InnovationPrediction Filter::predict_measurement(FeatureId id,
                                                 const PointMeasurementModel& model) const {
  const Eigen::Index o = offset_of(slot(id));
  InnovationPrediction out;
  out.prediction = model.predict(x_.head<3>(), x_.segment<3>(o));
  const Mat3& Hr = out.prediction.H_pose;
  const Mat3& Hf = out.prediction.H_feature;
  const Mat3 cross = Hr * P_.block<3, 3>(0, o) * Hf.transpose();
  const Mat3 Prr = P_.block<3, 3>(0, 0).selfadjointView<Eigen::Upper>();
  const Mat3 Pff = P_.block<3, 3>(o, o).selfadjointView<Eigen::Upper>();
  const Mat3 S = Hr * Prr * Hr.transpose() + cross + cross.transpose() + Hf * Pff * Hf.transpose();
  out.S = 0.5 * (S + S.transpose());
  out.S.diagonal() += model.noise_variance();
  return out;
}

std::uint32_t Filter::visibility(FeatureId id, const PointMeasurementModel& model) const {
  const std::size_t s = slot(id);
  const FeatureRecord& rec = records_[s];
  return model.visibility(x_.head<3>(), x_.segment<3>(offset_of(s)),
                          rec.view_at_init ? &*rec.view_at_init : nullptr);
}

void Filter::record_failed_attempt(FeatureId id) {
  ++records_[slot(id)].attempts;
}

UpdateResult Filter::update(FeatureId id, const PointMeasurementModel& model, const Vec3& z) {
  require(z.allFinite(), "Filter::update: measurement must be finite");
  const std::size_t s = slot(id);
  const Eigen::Index o = offset_of(s);
  FeatureRecord& rec = records_[s];
  ++rec.attempts;

  const InnovationPrediction ip = predict_measurement(id, model);
  UpdateResult result;
  result.innovation = model.innovation(z, ip.prediction.h);
  result.S = ip.S;
  const Eigen::LDLT<Mat3> ldlt(ip.S);
  result.nis = result.innovation.dot(ldlt.solve(result.innovation));
  if (!std::isfinite(result.nis) || (options_.gate_chi2 > 0.0 && result.nis > options_.gate_chi2)) {
    return result;
  }
  result.accepted = true;
  ++rec.successes;

  // Three sequential scalar updates, all linearised at the prior mean (as the batch update
  // is); each later row sees the innovation corrected by how far the earlier rows moved the
  // robot and the feature: nu_k - h_k (x - x_prior). For diagonal R this equals the batch
  // update exactly in the linear case.
  const Vec3 pose0 = x_.head<3>();
  const Vec3 feature0 = x_.segment<3>(o);
  const Vec3 r = model.noise_variance();
  for (int k = 0; k < kMeasurementDim; ++k) {
    const Eigen::RowVector3d hr = ip.prediction.H_pose.row(k);
    const Eigen::RowVector3d hf = ip.prediction.H_feature.row(k);
    const double correction = hr.dot(x_.head<3>() - pose0) + hf.dot(x_.segment<3>(o) - feature0);
    scalar_update(o, hr, hf, result.innovation(k) - correction, r(k));
  }
  x_(kPosePhi) = wrap_angle(x_(kPosePhi));
  return result;
}

void Filter::scalar_update(Eigen::Index o, const Eigen::RowVector3d& h_pose,
                           const Eigen::RowVector3d& h_feature, double innovation, double r) {
  const Eigen::Index n = n_;
  const Eigen::Index mid = o - kRobotDim;         // feature rows between robot and o
  const Eigen::Index tail = n - o - kFeatureDim;  // rows after the feature
  const Eigen::Vector3d hr = h_pose.transpose();
  const Eigen::Vector3d hf = h_feature.transpose();
  auto u = u_.head(n);
  // u = P h. h is non-zero only in the robot's and this feature's columns, so u is a sum of six
  // columns of the symmetric P (O(N)); with only the upper triangle stored, each column is read
  // down to the diagonal and continued along its row.
  const Mat3 Prr = P_.block<3, 3>(0, 0).selfadjointView<Eigen::Upper>();
  const Mat3 Pff = P_.block<3, 3>(o, o).selfadjointView<Eigen::Upper>();
  const Mat3 Prf = P_.block<3, 3>(0, o);
  u.head<3>() = Prr * hr + Prf * hf;
  u.segment(kRobotDim, mid).noalias() = P_.block(0, kRobotDim, 3, mid).transpose() * hr;
  u.segment(kRobotDim, mid).noalias() += P_.block(kRobotDim, o, mid, 3) * hf;
  u.segment<3>(o) = Prf.transpose() * hr + Pff * hf;
  u.tail(tail).noalias() = P_.block(0, o + 3, 3, tail).transpose() * hr;
  u.tail(tail).noalias() += P_.block(o, o + 3, 3, tail).transpose() * hf;

  const double s = hr.dot(u.head<3>()) + hf.dot(u.segment<3>(o)) + r;
  if (!(s > 0.0) || !std::isfinite(s)) {
    throw std::runtime_error("slam::Filter: innovation variance " + std::to_string(s) +
                             " is not positive; the covariance has lost positive definiteness");
  }
  x_.head(n).noalias() += (innovation / s) * u;
  if (!options_.joseph_form) {
    // P <- P - u u^T / s on the upper triangle: column j, rows 0..j. Columns of known
    // landmarks (u_j = 0) are skipped, so their zeros stay exact.
    const double inv_s = 1.0 / s;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double wj = u(j) * inv_s;
      if (wj != 0.0) P_.col(j).head(j + 1) -= wj * u.head(j + 1);
    }
  } else {
    // Joseph form for a scalar measurement, k = u / s:
    //   (I - k h) P (I - k h)^T + r k k^T = P - k u^T - u k^T + s k k^T, upper triangle.
    auto k = w_.head(n);
    k = u / s;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double kj = k(j);
      const double uj = u(j);
      if (kj == 0.0 && uj == 0.0) continue;
      P_.col(j).head(j + 1) -= k.head(j + 1) * uj + u.head(j + 1) * kj - k.head(j + 1) * (s * kj);
    }
  }
}

}  // namespace vergence::slam
