#include "vergence/slam/motion_model.hpp"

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

TEST(BicycleMotionModel, StraightAheadMovesAlongTheHeading) {
  const BicycleMotionModel model;
  const PoseVector p = model.apply({1.0, 2.0, 0.0}, {0.5, 0.0, 2.0});
  EXPECT_NEAR(p(kPoseX), 1.0, 1e-15);
  EXPECT_NEAR(p(kPoseZ), 3.0, 1e-15);
  EXPECT_NEAR(p(kPosePhi), 0.0, 1e-15);
  // Heading pi/2 points along +x.
  const PoseVector q = model.apply({0.0, 0.0, kPi / 2}, {1.0, 0.0, 1.0});
  EXPECT_NEAR(q(kPoseX), 1.0, 1e-15);
  EXPECT_NEAR(q(kPoseZ), 0.0, 1e-15);
}

TEST(BicycleMotionModel, QuarterCircleToTheLeftEndsAtRadiusRadius) {
  // Positive steering turns left, i.e. from +z towards +x; radius R = L / tan(s).
  BicycleOptions o;
  o.wheelbase_m = 0.5;
  const BicycleMotionModel model(o);
  const double s = 0.3;
  const double R = o.wheelbase_m / std::tan(s);
  const double v = 0.4;
  const double dt = (kPi / 2) * R / v;
  const PoseVector p = model.apply({0.0, 0.0, 0.0}, {v, s, dt});
  EXPECT_NEAR(p(kPoseX), R, 1e-12);
  EXPECT_NEAR(p(kPoseZ), R, 1e-12);
  EXPECT_NEAR(p(kPosePhi), kPi / 2, 1e-12);
}

TEST(BicycleMotionModel, ArcMatchesFineEulerIntegrationOfTheOde) {
  const BicycleMotionModel model;
  const BicycleControl u{0.7, -0.25, 1.3};
  PoseVector p(0.3, -0.2, 0.9);
  const PoseVector exact = model.apply(p, u);
  const int steps = 200000;
  const double h = u.dt_s / steps;
  for (int i = 0; i < steps; ++i) {
    const double phi_mid = p(kPosePhi) + 0.5 * h * u.speed_mps * std::tan(u.steering_rad) / 0.5;
    p(kPoseX) += h * u.speed_mps * std::sin(phi_mid);
    p(kPoseZ) += h * u.speed_mps * std::cos(phi_mid);
    p(kPosePhi) += h * u.speed_mps * std::tan(u.steering_rad) / 0.5;
  }
  EXPECT_NEAR((exact - p).norm(), 0.0, 1e-9);
}

TEST(BicycleMotionModel, JacobiansMatchFiniteDifferences) {
  const BicycleMotionModel model;
  const PoseVector poses[] = {{0.0, 0.0, 0.0}, {1.0, -2.0, 0.7}, {-3.0, 4.0, -2.5}};
  // Straight, the Taylor-series region (tiny turn), a moderate and a sharp turn, reversing.
  const BicycleControl controls[] = {
      {0.5, 0.0, 0.1}, {0.5, 1e-5, 0.1}, {0.3, 0.2, 0.5}, {1.0, -1.2, 0.8}, {-0.4, 0.5, 0.3}};
  for (const PoseVector& p : poses) {
    for (const BicycleControl& u : controls) {
      EXPECT_TRUE(jacobian_matches(
          model.jacobian_pose(p, u),
          [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return model.apply(x, u); }, p));
      EXPECT_TRUE(jacobian_matches(
          model.jacobian_control(p, u),
          [&](const Eigen::VectorXd& c) -> Eigen::VectorXd {
            return model.apply(p, {c(0), c(1), u.dt_s});
          },
          Eigen::Vector2d(u.speed_mps, u.steering_rad)));
    }
  }
}

TEST(BicycleMotionModel, StepGivesProcessNoiseFromTheControlNoise) {
  const BicycleMotionModel model;
  const PoseVector p(0.0, 0.0, 0.4);
  const BicycleControl u{0.5, 0.1, 0.2};
  const MotionStep step = model.step(p, u);
  const auto G = model.jacobian_control(p, u);
  const Mat3 expected = G * model.control_noise(u) * G.transpose();
  EXPECT_TRUE(step.Q.isApprox(expected, 1e-14));
  EXPECT_EQ(step.Q, step.Q.transpose());
  EXPECT_TRUE(step.pose.isApprox(model.apply(p, u)));
  EXPECT_TRUE(step.F.isApprox(model.jacobian_pose(p, u)));
  // sigma_v = 5 % of |v| + 0.005 m/s by default.
  EXPECT_NEAR(model.control_noise(u)(0, 0), std::pow(0.05 * 0.5 + 0.005, 2), 1e-18);
}

TEST(BicycleMotionModel, RefusesBadControlsAndOptionsWithAMessage) {
  const BicycleMotionModel model;
  EXPECT_THROW(model.step({0, 0, 0}, {0.1, 0.0, -1.0}), std::invalid_argument);
  EXPECT_THROW(model.step({0, 0, 0}, {0.1, 1.5, 0.1}), std::invalid_argument);
  EXPECT_THROW(model.step({0, 0, 0}, {std::nan(""), 0.0, 0.1}), std::invalid_argument);
  try {
    model.step({0, 0, 0}, {0.1, 0.0, -1.0});
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dt_s"), std::string::npos) << e.what();
  }
  BicycleOptions bad;
  bad.wheelbase_m = 0.0;
  EXPECT_THROW(BicycleMotionModel{bad}, std::invalid_argument);
}

TEST(OdometryMotionModel, IncrementBetweenRoundTrips) {
  const OdometryMotionModel model;
  const PoseVector a(1.0, 2.0, 2.8);
  const PoseVector b(0.4, 2.9, -2.9);  // crosses the +-pi seam
  const OdometryIncrement d = increment_between(a, b);
  const PoseVector c = model.apply(a, d);
  EXPECT_NEAR(c(kPoseX), b(kPoseX), 1e-14);
  EXPECT_NEAR(c(kPoseZ), b(kPoseZ), 1e-14);
  EXPECT_NEAR(wrap_angle(c(kPosePhi) - b(kPosePhi)), 0.0, 1e-14);
  EXPECT_NEAR(d.dphi_rad, wrap_angle(-2.9 - 2.8), 1e-14);
}

TEST(OdometryMotionModel, AgreesWithTheBicycleArc) {
  // The increment of a bicycle arc, fed through the odometry model, lands on the same pose.
  const BicycleMotionModel bike;
  const OdometryMotionModel odo;
  const PoseVector p(0.5, 0.5, -0.3);
  const PoseVector q = bike.apply(p, {0.6, 0.3, 0.7});
  const PoseVector r = odo.apply(p, increment_between(p, q));
  EXPECT_NEAR((q - r).norm(), 0.0, 1e-14);
}

TEST(OdometryMotionModel, JacobiansMatchFiniteDifferences) {
  const OdometryMotionModel model;
  const PoseVector poses[] = {{0.0, 0.0, 0.0}, {1.0, -2.0, 0.7}, {-3.0, 4.0, -2.5}};
  const OdometryIncrement incs[] = {{0.1, 0.0, 0.0}, {0.2, -0.05, 0.1}, {-0.1, 0.02, -0.3}};
  for (const PoseVector& p : poses) {
    for (const OdometryIncrement& u : incs) {
      EXPECT_TRUE(jacobian_matches(
          model.jacobian_pose(p, u),
          [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return model.apply(x, u); }, p));
      EXPECT_TRUE(jacobian_matches(
          model.jacobian_control(p, u),
          [&](const Eigen::VectorXd& c) -> Eigen::VectorXd {
            return model.apply(p, {c(0), c(1), c(2)});
          },
          Eigen::Vector3d(u.forward_m, u.left_m, u.dphi_rad)));
    }
  }
  EXPECT_THROW(model.step({0, 0, 0}, {std::nan(""), 0.0, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace vergence::slam
