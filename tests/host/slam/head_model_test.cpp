#include "vergence/slam/head_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "jacobian.hpp"
#include "test_support.hpp"

namespace vergence::slam {
namespace {

using vergence::test::jacobian_matches;
constexpr double kPi = std::numbers::pi;

HeadOptions offset_head() {
  HeadOptions o;
  o.head_forward_m = 0.12;
  o.head_left_m = -0.05;
  return o;
}

TEST(IdealisedHeadModel, DefaultsAreTheEscherHeadOfSceneLib) {
  const HeadOptions o;
  EXPECT_DOUBLE_EQ(o.interocular_m, 0.180);
  EXPECT_DOUBLE_EQ(o.head_height_m, 1.305);
  EXPECT_DOUBLE_EQ(o.sigma_pan_rad, 0.002);
  EXPECT_DOUBLE_EQ(o.sigma_elevation_rad, 0.01);
  EXPECT_DOUBLE_EQ(o.sigma_vergence_rad, 0.002);
  EXPECT_DOUBLE_EQ(o.max_length_ratio, 1.4);
  EXPECT_DOUBLE_EQ(o.max_view_angle_rad, kPi / 4);
}

TEST(IdealisedHeadModel, AnglesFollowTheFrameConventions) {
  const IdealisedHeadModel head;
  const double H = head.options().head_height_m;
  const double I = head.options().interocular_m;
  // Straight ahead at eye height, 5 m away.
  Vec3 m = head.predict({0, 0, 0}, {0.0, H, 5.0}).h;
  EXPECT_NEAR(m(0), 0.0, 1e-15);
  EXPECT_NEAR(m(1), 0.0, 1e-15);
  EXPECT_NEAR(m(2), std::atan(I / 10.0), 1e-15);
  // To the left (+x) is positive pan; above is positive elevation.
  m = head.predict({0, 0, 0}, {1.0, H + 1.0, 1.0}).h;
  EXPECT_NEAR(m(0), kPi / 4, 1e-15);
  EXPECT_NEAR(m(1), std::atan2(1.0, std::sqrt(2.0)), 1e-15);
  // A robot turned to face +x sees a feature on +x straight ahead.
  m = head.predict({0, 0, kPi / 2}, {3.0, H, 0.0}).h;
  EXPECT_NEAR(m(0), 0.0, 1e-15);
}

TEST(IdealisedHeadModel, JacobiansMatchFiniteDifferences) {
  for (const HeadOptions& o : {HeadOptions{}, offset_head()}) {
    const IdealisedHeadModel head(o);
    const PoseVector poses[] = {{0.0, 0.0, 0.0}, {0.5, -1.0, 0.8}, {-2.0, 3.0, -2.9}};
    const Vec3 features[] = {{0.3, 1.0, 4.0}, {-2.0, 2.2, 1.5}, {1.5, 0.2, -3.0}};
    for (const PoseVector& p : poses) {
      for (const Vec3& y : features) {
        const MeasurementPrediction mp = head.predict(p, y);
        EXPECT_TRUE(jacobian_matches(
            mp.H_pose,
            [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return head.predict(x, y).h; }, p));
        EXPECT_TRUE(jacobian_matches(
            mp.H_feature,
            [&](const Eigen::VectorXd& f) -> Eigen::VectorXd { return head.predict(p, f).h; }, y));
      }
    }
  }
}

TEST(IdealisedHeadModel, InverseModelInvertsAndItsJacobiansMatchFiniteDifferences) {
  for (const HeadOptions& o : {HeadOptions{}, offset_head()}) {
    const IdealisedHeadModel head(o);
    const PoseVector poses[] = {{0.0, 0.0, 0.0}, {0.5, -1.0, 0.8}, {-2.0, 3.0, -2.9}};
    const Vec3 zs[] = {{0.0, 0.0, 0.03}, {0.7, -0.2, 0.05}, {-1.2, 0.3, 0.012}};
    for (const PoseVector& p : poses) {
      for (const Vec3& z : zs) {
        const FeatureInitialisation init = head.initialise(p, z);
        EXPECT_NEAR((head.predict(p, init.position).h - z).norm(), 0.0, 1e-12);
        EXPECT_TRUE(jacobian_matches(
            init.G_pose,
            [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
              return head.initialise(x, z).position;
            },
            p));
        EXPECT_TRUE(jacobian_matches(
            init.G_meas,
            [&](const Eigen::VectorXd& m) -> Eigen::VectorXd {
              return head.initialise(p, m).position;
            },
            z, 1e-5));
      }
    }
  }
}

TEST(IdealisedHeadModel, InnovationWrapsPan) {
  const IdealisedHeadModel head;
  const Vec3 nu = head.innovation({kPi - 0.01, 0.0, 0.05}, {-kPi + 0.01, 0.0, 0.04});
  EXPECT_NEAR(nu(0), -0.02, 1e-12);
  EXPECT_NEAR(nu(2), 0.01, 1e-15);
}

TEST(IdealisedHeadModel, InitialiseRefusesMeasurementsItCannotInvert) {
  const IdealisedHeadModel head;
  EXPECT_THROW(head.initialise({0, 0, 0}, {0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(head.initialise({0, 0, 0}, {0.0, 0.0, -0.1}), std::invalid_argument);
  EXPECT_THROW(head.initialise({0, 0, 0}, {0.0, 1.6, 0.1}), std::invalid_argument);
  EXPECT_THROW(head.initialise({0, 0, 0}, {std::nan(""), 0.0, 0.1}), std::invalid_argument);
}

TEST(IdealisedHeadModel, VisibilityTestsJointLimitsLengthRatioAndAngle) {
  const IdealisedHeadModel head;
  const double H = head.options().head_height_m;
  const PoseVector origin(0, 0, 0);
  const Vec3 ahead(0.0, H, 3.0);
  const Vec3 view0 = head.view_vector(origin, ahead);
  EXPECT_EQ(head.visibility(origin, ahead, &view0), kVisible);
  EXPECT_EQ(head.visibility(origin, ahead, nullptr), kVisible);
  // Behind the robot: beyond the pan limit.
  EXPECT_NE(head.visibility(origin, {0.0, H, -3.0}, nullptr) & kPanLimit, 0u);
  // High above: beyond the elevation limit (40 deg).
  EXPECT_NE(head.visibility(origin, {0.0, H + 3.0, 1.0}, nullptr) & kElevationLimit, 0u);
  // Closer than the vergence limit allows: gamma = atan(I / 2r) > 45 deg when r < I / 2.
  EXPECT_NE(head.visibility(origin, {0.0, H, 0.05}, nullptr) & kVergenceLimit, 0u);
  // Driven 1.5 m towards it: length ratio 3 / 1.5 = 2 > 1.4.
  EXPECT_EQ(head.visibility({0.0, 1.5, 0.0}, ahead, &view0), kLengthRatio);
  // Driven 0.5 m: ratio 1.2, still matchable.
  EXPECT_EQ(head.visibility({0.0, 0.5, 0.0}, ahead, &view0), kVisible);
  // Seen from the side (60 deg away) at the same distance: viewing angle.
  const PoseVector side(3.0 * std::sin(kPi / 3), 3.0 - 3.0 * std::cos(kPi / 3), -kPi / 3);
  EXPECT_EQ(head.visibility(side, ahead, &view0), kViewingAngle);
}

TEST(IdealisedHeadModel, RefusesBadOptionsWithAMessage) {
  HeadOptions o;
  o.interocular_m = -1.0;
  try {
    IdealisedHeadModel head(o);
    ADD_FAILURE() << "accepted a negative interocular distance";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("interocular_m"), std::string::npos);
  }
  HeadOptions p;
  p.sigma_pan_rad = 0.0;
  EXPECT_THROW(IdealisedHeadModel{p}, std::invalid_argument);
}

}  // namespace
}  // namespace vergence::slam
