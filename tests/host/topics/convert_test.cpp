#include "vergence/topics/convert.hpp"
#include "transform_isometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "vergence/topics/names.hpp"

namespace {

namespace topics = vergence::topics;
using vergence::common::GroundPose;

using vergence::testing::isometry;

TEST(Convert, WorldPointsTakeRosAxesForwardLeftUp) {
  // W: 1 m left, 2 m up, 3 m forward → ROS: X 3 forward, Y 1 left, Z 2 up.
  const topics::Point p = topics::ros_point(1.0, 2.0, 3.0);
  EXPECT_EQ(p.x, 3.0);
  EXPECT_EQ(p.y, 1.0);
  EXPECT_EQ(p.z, 2.0);
}

TEST(Convert, HeadingTowardsTheLeftIsAPositiveYaw) {
  // φ = +90°: facing W's +x (left). In ROS the robot faces +Y: yaw +90°, counter-clockwise.
  const topics::Pose p = topics::ros_pose({0.5, 2.0, std::numbers::pi / 2});
  EXPECT_EQ(p.position.x, 2.0);
  EXPECT_EQ(p.position.y, 0.5);
  const Eigen::Quaterniond q{p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z};
  const Eigen::Vector3d forward = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.x(), 0.0, 1e-12);
  EXPECT_NEAR(forward.y(), 1.0, 1e-12);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
}

TEST(Convert, TheYawOfAYawQuaternionIsItsYaw) {
  for (const double yaw : {0.0, 0.3, -1.2, 3.0, -3.0})
    EXPECT_NEAR(topics::yaw_of(topics::yaw_quaternion(yaw)), yaw, 1e-12) << yaw;
}

TEST(Convert, PoseCovarianceLandsOnXYAndYaw) {
  // Over (x, z, φ): var x 1, var z 2, var φ 3, cov(x, φ) 0.5.
  const topics::Covariance3 c{1.0, 0.0, 0.5, 0.0, 2.0, 0.0, 0.5, 0.0, 3.0};
  const topics::Covariance6 r = topics::ros_pose_covariance(c);
  EXPECT_EQ(r[0 * 6 + 0], 2.0) << "X is W's z";
  EXPECT_EQ(r[1 * 6 + 1], 1.0) << "Y is W's x";
  EXPECT_EQ(r[5 * 6 + 5], 3.0) << "yaw is φ";
  EXPECT_EQ(r[1 * 6 + 5], 0.5);
  EXPECT_EQ(r[5 * 6 + 1], 0.5);
  double rest = 0.0;
  for (const double v : r)
    rest += std::abs(v);
  EXPECT_EQ(rest, 2.0 + 1.0 + 3.0 + 0.5 + 0.5) << "nothing else is set";
}

TEST(Convert, MapToOdomToBaseLinkIsTheEstimate) {
  const GroundPose estimate{1.2, 3.4, 0.7};
  const GroundPose odometry{-0.3, 2.9, 0.45};  // drifted
  const topics::TFMessage tf = topics::ground_transforms(topics::Time{5, 0}, estimate, odometry);
  ASSERT_EQ(tf.transforms.size(), 2U);
  EXPECT_EQ(tf.transforms[0].header.frame_id, topics::frame::kMap);
  EXPECT_EQ(tf.transforms[0].child_frame_id, topics::frame::kOdom);
  EXPECT_EQ(tf.transforms[1].header.frame_id, topics::frame::kOdom);
  EXPECT_EQ(tf.transforms[1].child_frame_id, topics::frame::kBaseLink);
  const Eigen::Isometry3d base_in_map =
      isometry(tf.transforms[0].transform) * isometry(tf.transforms[1].transform);
  const topics::Pose want = topics::ros_pose(topics::to_message(estimate));
  EXPECT_NEAR(base_in_map.translation().x(), want.position.x, 1e-12);
  EXPECT_NEAR(base_in_map.translation().y(), want.position.y, 1e-12);
  EXPECT_NEAR(base_in_map.translation().z(), 0.0, 1e-12);
  const Eigen::Vector3d forward = base_in_map.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()), estimate.phi_rad, 1e-12);
}

TEST(Convert, LandmarkMarkersAreThreeSigmaEllipsoidsWithLabels) {
  topics::FeatureMap map;
  map.header.stamp = {10, 0};
  topics::Feature a;
  a.id = 4;
  a.label = "door";
  a.kind = "known";
  a.position = {1.0, 1.5, 6.0};  // W
  // σ: 0.1 m along W's x, 0.2 along y, 0.3 along z, and a correlation of x and z.
  a.covariance = {0.01, 0.0, 0.004, 0.0, 0.04, 0.0, 0.004, 0.0, 0.09};
  topics::Feature b;
  b.id = 7;
  b.position = {-1.0, 0.5, 3.0};
  b.covariance = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // a feature known exactly
  map.features = {a, b};
  const topics::MarkerArray m = topics::landmark_markers(map, 7U);
  ASSERT_EQ(m.markers.size(), 5U);
  EXPECT_EQ(m.markers[0].action, topics::Marker::kDeleteAll);
  const topics::Marker& sphere = m.markers[1];
  EXPECT_EQ(sphere.ns, "features");
  EXPECT_EQ(sphere.id, 4);
  EXPECT_EQ(sphere.header.frame_id, topics::frame::kMap);
  EXPECT_EQ(sphere.type, topics::Marker::kSphere);
  EXPECT_EQ(sphere.pose.position.x, 6.0);
  EXPECT_EQ(sphere.pose.position.y, 1.0);
  EXPECT_EQ(sphere.pose.position.z, 1.5);
  // The ellipsoid's axes and lengths give back the covariance in ROS's axes: R diag((s/6)²) Rᵀ.
  const Eigen::Quaterniond q{sphere.pose.orientation.w, sphere.pose.orientation.x,
                             sphere.pose.orientation.y, sphere.pose.orientation.z};
  const Eigen::Vector3d sigma{sphere.scale.x / 6.0, sphere.scale.y / 6.0, sphere.scale.z / 6.0};
  const Eigen::Matrix3d back = q.toRotationMatrix() * sigma.cwiseProduct(sigma).asDiagonal() *
                               q.toRotationMatrix().transpose();
  const topics::Covariance3 want = topics::ros_point_covariance(a.covariance);
  for (Eigen::Index i = 0; i < 3; ++i)
    for (Eigen::Index j = 0; j < 3; ++j)
      EXPECT_NEAR(back(i, j), want[static_cast<std::size_t>(i * 3 + j)], 1e-12) << i << "," << j;
  EXPECT_EQ(want[0], 0.09) << "ROS X is W's z";
  EXPECT_EQ(want[0 * 3 + 1], 0.004) << "cov(X, Y) is cov(z, x)";
  const topics::Marker& label = m.markers[2];
  EXPECT_EQ(label.ns, "labels");
  EXPECT_EQ(label.type, topics::Marker::kTextViewFacing);
  EXPECT_EQ(label.text, "door");
  EXPECT_GT(label.pose.position.z, sphere.pose.position.z) << "above the feature";
  const topics::Marker& exact = m.markers[3];
  EXPECT_EQ(exact.id, 7);
  EXPECT_GT(exact.scale.x, 0.0) << "a feature known exactly is still drawn";
  EXPECT_EQ(m.markers[4].text, "#7") << "no label: the id";
  EXPECT_NE(exact.color.r, sphere.color.r) << "the fixated feature is marked";
}

}  // namespace
