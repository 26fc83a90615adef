#include "vergence/slam/selection.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "vergence/slam/motion_model.hpp"

namespace vergence::slam {
namespace {

TEST(EllipsoidVolume, IsFourThirdsPiNSigmaCubedTimesTheSemiAxes) {
  const Mat3 S = Vec3(4.0, 9.0, 1.0).asDiagonal();
  EXPECT_NEAR(ellipsoid_volume(S, 1.0), 4.0 / 3.0 * std::numbers::pi * 6.0, 1e-12);
  EXPECT_NEAR(ellipsoid_volume(S, 3.0), 27.0 * 4.0 / 3.0 * std::numbers::pi * 6.0, 1e-10);
  // Invariant under rotation.
  const Mat3 Rz = Eigen::AngleAxisd(0.7, Vec3(0.2, 0.5, 0.8).normalized()).toRotationMatrix();
  EXPECT_NEAR(ellipsoid_volume(Rz * S * Rz.transpose(), 1.0), ellipsoid_volume(S, 1.0), 1e-11);
  // A singular S has no volume.
  EXPECT_EQ(ellipsoid_volume(Vec3(1.0, 1.0, 0.0).asDiagonal(), 3.0), 0.0);
}

// §V-A: with R constant, a feature initialised from a measurement has S = 2R whatever its
// position and whatever the robot's uncertainty, so all new features score the same V_S; after
// one (zero-innovation) measurement each, S = 1.5 R for each, again the same.
TEST(Selection, FeaturesJustInitialisedAllHaveTheSameVolume) {
  const IdealisedHeadModel head;
  const BicycleMotionModel bike;
  Mat3 P0;
  P0 << 0.01, 0.002, 0.001, 0.002, 0.02, -0.003, 0.001, -0.003, 0.004;
  Filter f({0.2, 0.3, 0.1}, P0);
  f.predict(bike.step(f.pose(), {0.3, 0.2, 1.0}));
  const Vec3 zs[] = {{0.3, 0.05, 0.03}, {-0.8, -0.2, 0.02}, {1.2, 0.3, 0.08}, {-0.1, 0.4, 0.01}};
  std::vector<FeatureId> ids;
  for (const Vec3& z : zs)
    ids.push_back(f.add_feature(head, z));
  const Mat3 R = head.noise_variance().asDiagonal();
  const double v_new = ellipsoid_volume(2.0 * R, 3.0);
  for (const FeatureScore& s : score_features(f, head)) {
    ASSERT_EQ(s.visibility, kVisible);
    EXPECT_NEAR(s.volume / v_new, 1.0, 1e-9) << "feature " << s.id;
    EXPECT_LT((s.S - 2.0 * R).cwiseAbs().maxCoeff(), 1e-12 * R.maxCoeff() * 1e3);
  }
  for (FeatureId id : ids) {
    ASSERT_TRUE(f.update(id, head, f.predict_measurement(id, head).prediction.h).accepted);
  }
  const double v_once = ellipsoid_volume(1.5 * R, 3.0);
  for (const FeatureScore& s : score_features(f, head)) {
    EXPECT_NEAR(s.volume / v_once, 1.0, 1e-9) << "feature " << s.id;
  }
}

TEST(Selection, PicksTheVisibleFeatureWithTheLargestVolume) {
  const IdealisedHeadModel head;
  Filter f({0, 0, 0}, Mat3::Identity() * 1e-4);
  const double H = head.options().head_height_m;
  const FeatureId small = f.add_prior_feature({0.0, H, 3.0}, Mat3::Identity() * 1e-4);
  const FeatureId large = f.add_prior_feature({1.0, H, 3.0}, Mat3::Identity() * 4e-2);
  const FeatureId behind = f.add_prior_feature({0.0, H, -3.0}, Mat3::Identity() * 1.0);
  const auto scores = score_features(f, head);
  ASSERT_EQ(scores.size(), 3u);
  EXPECT_NE(scores[2].visibility & kPanLimit, 0u);
  EXPECT_EQ(scores[2].volume, 0.0);
  EXPECT_GT(scores[1].volume, scores[0].volume);
  EXPECT_EQ(select_feature(f, head), large);
  f.remove_feature(large);
  EXPECT_EQ(select_feature(f, head), small);
  f.remove_feature(small);
  EXPECT_FALSE(select_feature(f, head).has_value());
  (void)behind;
}

}  // namespace
}  // namespace vergence::slam
