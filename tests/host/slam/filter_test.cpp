#include "vergence/slam/filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <stdexcept>

#include "test_support.hpp"
#include "vergence/slam/motion_model.hpp"

namespace vergence::slam {
namespace {

using testing::min_eigenvalue;

Mat3 small_pose_cov() {
  Mat3 c;
  c << 4e-4, 1e-5, 2e-5, 1e-5, 3e-4, -1e-5, 2e-5, -1e-5, 1e-4;
  return c;
}

// A map with a few features initialised from measurements and a couple of steps of motion,
// so that every block of P is non-trivial.
struct Scene {
  IdealisedHeadModel head;
  BicycleMotionModel bike;
  Filter filter{PoseVector(0.1, -0.2, 0.05), small_pose_cov()};
  std::vector<FeatureId> ids;

  explicit Scene(FilterOptions options = {})
      : filter(PoseVector(0.1, -0.2, 0.05), small_pose_cov(), options) {
    const Vec3 zs[] = {{0.3, 0.05, 0.03}, {-0.5, -0.1, 0.02}, {0.9, 0.1, 0.04}, {-1.1, 0.0, 0.05}};
    for (const Vec3& z : zs) {
      ids.push_back(filter.add_feature(head, z));
      filter.predict(bike.step(filter.pose(), {0.3, 0.1, 0.5}));
    }
  }
};

TEST(Filter, PredictionEqualsTheDenseFormulaAndTouchesOnlyRobotRows) {
  Scene sc;
  const Eigen::MatrixXd P0 = sc.filter.covariance();
  const MotionStep step = sc.bike.step(sc.filter.pose(), {0.4, -0.2, 0.3});
  sc.filter.predict(step);
  const Eigen::Index n = P0.rows();
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
  F.topLeftCorner<3, 3>() = step.F;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  Q.topLeftCorner<3, 3>() = step.Q;
  const Eigen::MatrixXd expected = F * P0 * F.transpose() + Q;
  const Eigen::MatrixXd P1 = sc.filter.covariance();
  EXPECT_LT((P1 - expected).cwiseAbs().maxCoeff(), 1e-15);
  // Feature-feature blocks are bit-for-bit unchanged.
  EXPECT_EQ(P1.bottomRightCorner(n - 3, n - 3), P0.bottomRightCorner(n - 3, n - 3));
  EXPECT_EQ(P1, P1.transpose());
  EXPECT_TRUE(sc.filter.pose().isApprox(step.pose));
}

TEST(Filter, InitialisationFillsRowsAndColumnsThroughTheInverseModelJacobians) {
  Scene sc;
  const Eigen::MatrixXd P0 = sc.filter.covariance();
  const PoseVector pose = sc.filter.pose();
  const Vec3 z(0.2, 0.1, 0.03);
  const FeatureId id = sc.filter.add_feature(sc.head, z);
  const FeatureInitialisation init = sc.head.initialise(pose, z);
  // Augmented-state Jacobian J = [I 0; G_r 0 ... ; 0 G_z] applied to blkdiag(P0, R).
  const Eigen::Index n = P0.rows();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + 3, n + 3);
  J.topLeftCorner(n, n).setIdentity();
  J.block<3, 3>(n, 0) = init.G_pose;
  J.block<3, 3>(n, n) = init.G_meas;
  Eigen::MatrixXd Paug = Eigen::MatrixXd::Zero(n + 3, n + 3);
  Paug.topLeftCorner(n, n) = P0;
  Paug.block<3, 3>(n, n) = sc.head.noise_variance().asDiagonal();
  const Eigen::MatrixXd expected = J * Paug * J.transpose();
  EXPECT_LT((sc.filter.covariance() - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(sc.filter.feature_position(id).isApprox(init.position));
  EXPECT_EQ(sc.filter.record(id).kind, FeatureKind::estimated);
  ASSERT_TRUE(sc.filter.record(id).view_at_init.has_value());
}

// The dense EKF update, linearised at the prior mean: K = P H^T S^-1, x += K nu,
// P = (I - K H) P.
void dense_update(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::MatrixXd& H, const Vec3& nu,
                  const Mat3& R) {
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  x += K * nu;
  P = ((Eigen::MatrixXd::Identity(P.rows(), P.rows()) - K * H) * P).eval();
}

class UpdateForm : public ::testing::TestWithParam<bool> {};

TEST_P(UpdateForm, SequentialScalarUpdatesEqualTheBatchUpdate) {
  FilterOptions opt;
  opt.joseph_form = GetParam();
  Scene sc(opt);
  Eigen::VectorXd x = sc.filter.state();
  Eigen::MatrixXd P = sc.filter.covariance();
  const FeatureId id = sc.ids[2];
  const InnovationPrediction ip = sc.filter.predict_measurement(id, sc.head);
  const Vec3 z = ip.prediction.h + Vec3(0.003, -0.004, 0.001);
  const UpdateResult res = sc.filter.update(id, sc.head, z);
  ASSERT_TRUE(res.accepted);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, P.rows());
  H.leftCols<3>() = ip.prediction.H_pose;
  H.middleCols<3>(3 + 3 * static_cast<Eigen::Index>(sc.filter.slot(id))) = ip.prediction.H_feature;
  dense_update(x, P, H, res.innovation, sc.head.noise_variance().asDiagonal());
  EXPECT_LT((sc.filter.state() - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sc.filter.covariance() - P).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(res.nis, res.innovation.dot(ip.S.inverse() * res.innovation), 1e-9);
}

TEST_P(UpdateForm, CovarianceStaysPositiveDefiniteOverManyUpdates) {
  FilterOptions opt;
  opt.joseph_form = GetParam();
  Scene sc(opt);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 200; ++k) {
    const FeatureId id = sc.ids[static_cast<std::size_t>(k) % sc.ids.size()];
    const Vec3 z = sc.filter.predict_measurement(id, sc.head).prediction.h +
                   testing::gaussian3(rng, sc.head.noise_variance().cwiseSqrt());
    sc.filter.update(id, sc.head, z);
    sc.filter.predict(sc.bike.step(sc.filter.pose(), {0.1, 0.05, 0.1}));
  }
  const Eigen::MatrixXd P = sc.filter.covariance();
  EXPECT_GT(min_eigenvalue(P), 0.0);
}

INSTANTIATE_TEST_SUITE_P(StandardAndJoseph, UpdateForm, ::testing::Bool());

TEST(Filter, GateRejectsOutliersAndCountsAttempts) {
  Scene sc;
  const FeatureId id = sc.ids[0];
  const Eigen::MatrixXd P0 = sc.filter.covariance();
  const Vec3 h = sc.filter.predict_measurement(id, sc.head).prediction.h;
  const UpdateResult bad = sc.filter.update(id, sc.head, h + Vec3(0.5, 0.0, 0.0));
  EXPECT_FALSE(bad.accepted);
  EXPECT_GT(bad.nis, sc.filter.options().gate_chi2);
  EXPECT_EQ(sc.filter.covariance(), P0);
  EXPECT_EQ(sc.filter.record(id).attempts, 1u);
  EXPECT_EQ(sc.filter.record(id).successes, 0u);
  EXPECT_TRUE(sc.filter.update(id, sc.head, h).accepted);
  sc.filter.record_failed_attempt(id);
  EXPECT_EQ(sc.filter.record(id).attempts, 3u);
  EXPECT_EQ(sc.filter.record(id).successes, 1u);
}

TEST(Filter, DeletingAFeatureEqualsNeverHavingHadIt) {
  // A: features 0..3, B: the same without feature 1. Same predictions, and updates of the
  // others; then A deletes feature 1. Every remaining block must be identical.
  const IdealisedHeadModel head;
  const BicycleMotionModel bike;
  const Vec3 zs[] = {{0.3, 0.05, 0.03}, {-0.5, -0.1, 0.02}, {0.9, 0.1, 0.04}, {-1.1, 0.0, 0.05}};
  Filter a({0, 0, 0}, small_pose_cov());
  Filter b({0, 0, 0}, small_pose_cov());
  std::vector<FeatureId> ia, ib;
  for (int k = 0; k < 4; ++k) {
    ia.push_back(a.add_feature(head, zs[k]));
    if (k != 1) ib.push_back(b.add_feature(head, zs[k]));
  }
  std::mt19937_64 rng(3);
  for (int step = 0; step < 30; ++step) {
    const BicycleControl u{0.2, 0.1, 0.3};
    a.predict(bike.step(a.pose(), u));
    b.predict(bike.step(b.pose(), u));
    const std::size_t which = static_cast<std::size_t>(step) % 3;
    const FeatureId fa = ia[which == 0 ? 0 : which + 1];
    const FeatureId fb = ib[which];
    const Vec3 z = a.predict_measurement(fa, head).prediction.h +
                   testing::gaussian3(rng, head.noise_variance().cwiseSqrt());
    a.update(fa, head, z);
    b.update(fb, head, z);
  }
  a.remove_feature(ia[1]);
  ASSERT_EQ(a.feature_count(), 3u);
  EXPECT_FALSE(a.contains(ia[1]));
  EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((a.state() - b.state()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ(a.slot(ia[3]), 2u);
  EXPECT_THROW((void)a.slot(ia[1]), std::out_of_range);
}

TEST(Filter, DeletionExcisesRowsAndColumnsAnywhereInTheMap) {
  Scene sc;
  const Eigen::MatrixXd P0 = sc.filter.covariance();
  sc.filter.remove_feature(sc.ids[0]);  // first
  sc.filter.remove_feature(sc.ids[3]);  // last
  const Eigen::MatrixXd P1 = sc.filter.covariance();
  ASSERT_EQ(P1.rows(), 9);
  std::vector<Eigen::Index> keep = {0, 1, 2, 6, 7, 8, 9, 10, 11};
  for (std::size_t i = 0; i < keep.size(); ++i) {
    for (std::size_t j = 0; j < keep.size(); ++j) {
      EXPECT_EQ(P1(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)),
                P0(keep[i], keep[j]));
    }
  }
  // The map can grow again after deletions.
  const FeatureId id = sc.filter.add_feature(sc.head, {0.1, 0.0, 0.03});
  EXPECT_EQ(sc.filter.slot(id), 2u);
}

TEST(Filter, KnownLandmarkKeepsZeroCovarianceAndCorrectsTheRobot) {
  const IdealisedHeadModel head;
  const BicycleMotionModel bike;
  Filter f({0, 0, 0}, small_pose_cov());
  const Vec3 landmark(0.5, 1.0, 3.0);
  const FeatureId known = f.add_known_feature(landmark);
  const FeatureId other = f.add_feature(head, {-0.4, 0.0, 0.03});
  std::mt19937_64 rng(11);
  for (int k = 0; k < 50; ++k) {
    f.predict(bike.step(f.pose(), {0.05, 0.0, 0.2}));
    const FeatureId id = k % 2 == 0 ? known : other;
    const Mat3 before = f.pose_covariance();
    const Vec3 z = f.predict_measurement(id, head).prediction.h +
                   testing::gaussian3(rng, head.noise_variance().cwiseSqrt());
    ASSERT_TRUE(f.update(id, head, z).accepted);
    if (id == known) {
      EXPECT_LT(f.pose_covariance().trace(), before.trace());
    }
  }
  EXPECT_EQ(f.feature_position(known), landmark);
  const Eigen::MatrixXd P = f.covariance();
  const Eigen::Index o = 3 + 3 * static_cast<Eigen::Index>(f.slot(known));
  EXPECT_TRUE((P.middleRows(o, 3).array() == 0.0).all());
  EXPECT_TRUE((P.middleCols(o, 3).array() == 0.0).all());
  EXPECT_GT(min_eigenvalue(P), -1e-18);
  EXPECT_EQ(f.record(known).kind, FeatureKind::known);
}

TEST(Filter, PriorLandmarkEntersWithItsCovarianceUncorrelated) {
  Scene sc;
  Mat3 C = Mat3::Identity() * 0.01;
  C(0, 2) = C(2, 0) = 0.002;
  const FeatureId id = sc.filter.add_prior_feature({1.0, 1.0, 4.0}, C);
  EXPECT_EQ(sc.filter.feature_covariance(id), C);
  EXPECT_TRUE(sc.filter.robot_feature_covariance(id).isZero(0.0));
  EXPECT_EQ(sc.filter.record(id).kind, FeatureKind::prior);
  const Vec3 z = sc.filter.predict_measurement(id, sc.head).prediction.h + Vec3(0.01, 0, 0);
  ASSERT_TRUE(sc.filter.update(id, sc.head, z).accepted);
  EXPECT_LT(sc.filter.feature_covariance(id).trace(), C.trace());
  Mat3 bad = C;
  bad(0, 1) = 1.0;
  EXPECT_THROW(sc.filter.add_prior_feature({0, 0, 1}, bad), std::invalid_argument);
}

TEST(Filter, MapGrowsPastItsInitialCapacity) {
  FilterOptions opt;
  opt.initial_feature_capacity = 2;
  const IdealisedHeadModel head;
  Filter f({0, 0, 0}, small_pose_cov(), opt);
  for (int k = 0; k < 20; ++k)
    f.add_feature(head, {0.05 * k - 0.5, 0.0, 0.03});
  EXPECT_EQ(f.state_size(), 63);
  EXPECT_GT(min_eigenvalue(f.covariance()), -1e-15);
}

TEST(Filter, RefusesBadInputWithAMessage) {
  const IdealisedHeadModel head;
  Mat3 asym = Mat3::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(Filter({0, 0, 0}, asym), std::invalid_argument);
  Filter f({0, 0, 0}, Mat3::Zero());
  try {
    (void)f.feature_position(42);
    ADD_FAILURE();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("42"), std::string::npos);
  }
  const FeatureId id = f.add_feature(head, {0.0, 0.0, 0.03});
  EXPECT_THROW(f.update(id, head, {std::nan(""), 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(f.add_feature(head, {0.0, 0.0, -0.03}), std::invalid_argument);
  EXPECT_EQ(f.feature_count(), 1u);
}

}  // namespace
}  // namespace vergence::slam
