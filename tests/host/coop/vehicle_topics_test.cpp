// What a grid vehicle puts on the typed stream, message by message.
#include "vergence/coop/vehicle_topics.hpp"
#include "transform_isometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "vergence/grid/map_io.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::coop {
namespace {

TEST(VehicleTopics, NamesAreTheVehiclesOwn) {
  const VehicleNames n{"a"};
  EXPECT_EQ(n.scan, "/a/scan");
  EXPECT_EQ(n.local_map, "/a/local_map");
  EXPECT_EQ(n.local_map_frame, "a/local_map");
  EXPECT_EQ(n.base_frame, "a/base_link");
}

TEST(VehicleTopics, TheGridIsAnOccupancyGridWithUnknownCells) {
  grid::OccupancyGrid map{4, 3, 0.5, {-1.0, -0.75, 0.0}};
  map.set_log_odds(1, 0, 4.0F);   // occupied
  map.set_log_odds(2, 0, -4.0F);  // free
  const topics::OccupancyGrid m = occupancy_message(map, {5, 0}, "a/local_map");
  EXPECT_EQ(m.header.frame_id, "a/local_map");
  EXPECT_EQ(m.info.width, 4U);
  EXPECT_EQ(m.info.height, 3U);
  EXPECT_FLOAT_EQ(m.info.resolution, 0.5F);
  EXPECT_EQ(m.info.origin.position.x, -1.0);
  EXPECT_EQ(m.info.origin.position.y, -0.75);
  ASSERT_EQ(m.data.size(), 12U);
  EXPECT_EQ(m.data[0], -1) << "never observed: unknown";
  EXPECT_GT(m.data[1], 90);
  EXPECT_LT(m.data[2], 10);
  EXPECT_GE(m.data[2], 0);
}

TEST(VehicleTopics, TheMessageBackIsTheGridAndItsMapServerFiles) {
  grid::OccupancyGrid map{4, 3, 0.5, {-1.0, -0.75, 0.4}};
  map.set_log_odds(1, 0, 4.0F);
  map.set_log_odds(2, 1, -4.0F);
  const topics::OccupancyGrid m = occupancy_message(map, {5, 0}, "a/local_map");
  const grid::Pose2 origin = grid_origin(m);
  EXPECT_EQ(origin.x, -1.0);
  EXPECT_EQ(origin.y, -0.75);
  EXPECT_NEAR(origin.theta, 0.4, 1e-12);
  EXPECT_EQ(grid::cells_from_grid(grid_of(m, 0.5)), m.data);
  const std::filesystem::path yaml =
      std::filesystem::path{::testing::TempDir()} / "vehicle_topics_map.yaml";
  save_map_files(m, yaml);
  const grid::OccupancyGrid back = grid::load_map(yaml);
  EXPECT_EQ(back.width(), 4);
  EXPECT_EQ(back.height(), 3);
  EXPECT_DOUBLE_EQ(back.resolution_m(), 0.5);
  EXPECT_NEAR(back.origin().theta, 0.4, 1e-6);
  EXPECT_GT(back.probability(1, 0), 0.5) << "occupied stays occupied";
  EXPECT_LT(back.probability(2, 1), 0.5) << "free stays free";
}

TEST(VehicleTopics, AScanWithoutAReturnIsInfinity) {
  vision::LaserScan s;
  s.time_s = 1.25;
  s.angle_min_rad = -0.5;
  s.angle_increment_rad = 0.25;
  s.max_range_m = 30.0;
  s.ranges_m = {1.0F, 30.0F, std::numeric_limits<float>::quiet_NaN(), 12.5F, 0.0F};
  const topics::LaserScan m = scan_message(s, "a/laser");
  EXPECT_EQ(m.header.stamp, (topics::Time{1, 250'000'000}));
  EXPECT_FLOAT_EQ(m.angle_max, 0.5F);
  EXPECT_FLOAT_EQ(m.range_max, 30.0F);
  ASSERT_EQ(m.ranges.size(), 5U);
  EXPECT_EQ(m.ranges[0], 1.0F);
  EXPECT_TRUE(std::isinf(m.ranges[1])) << "at the maximum range: no return";
  EXPECT_TRUE(std::isinf(m.ranges[2]));
  EXPECT_EQ(m.ranges[3], 12.5F);
  EXPECT_TRUE(std::isinf(m.ranges[4]));
}

TEST(VehicleTopics, APlanarPoseKeepsItsCovarianceOnXYAndYaw) {
  Eigen::Matrix3d c;
  c << 4, 1, 0.5, 1, 9, 0, 0.5, 0, 0.01;
  const auto m = planar_pose_message({2.0, 3.0, std::numbers::pi / 2}, c, {1, 0}, "map");
  EXPECT_EQ(m.pose.pose.position.x, 2.0);
  EXPECT_NEAR(m.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(m.pose.covariance[0], 4.0);
  EXPECT_EQ(m.pose.covariance[7], 9.0);
  EXPECT_EQ(m.pose.covariance[35], 0.01);
  EXPECT_EQ(m.pose.covariance[1], 1.0);
  EXPECT_EQ(m.pose.covariance[5], 0.5);
}

TEST(VehicleTopics, ObjectsAreBoxesAndTheOnesBothSawStandOut) {
  grid::MovingObject own;
  own.min = {1.0, 2.0};
  own.max = {2.0, 2.5};
  grid::MovingObject both = own;
  both.sources = 3;
  const topics::MarkerArray m = object_markers({own}, {both}, {2, 0}, "a/local_map");
  ASSERT_EQ(m.markers.size(), 3U);
  EXPECT_EQ(m.markers[0].action, topics::Marker::kDeleteAll);
  EXPECT_EQ(m.markers[1].ns, "own");
  EXPECT_EQ(m.markers[1].type, topics::Marker::kCube);
  EXPECT_EQ(m.markers[1].pose.position.x, 1.5);
  EXPECT_EQ(m.markers[1].pose.position.y, 2.25);
  EXPECT_EQ(m.markers[1].scale.x, 1.0);
  EXPECT_EQ(m.markers[1].scale.y, 0.5);
  EXPECT_EQ(m.markers[2].ns, "fused");
  EXPECT_NE(m.markers[2].color.g, m.markers[1].color.g);
}

using testing::isometry;

TEST(VehicleTopics, TheTransformsChainTheGlobalFrameThroughOdomToTheVehicle) {
  const VehicleNames n{"b"};
  const grid::Pose2 map_in_global{10.0, -5.0, 0.3};
  const grid::Pose2 pose{2.0, 1.0, -0.2};
  const grid::Pose2 odometry{2.3, 0.6, -0.1};  // drifted from the matched pose
  const topics::TFMessage tf = vehicle_transforms(n, map_in_global, pose, odometry, {3, 0});
  ASSERT_EQ(tf.transforms.size(), 3U);
  EXPECT_EQ(tf.transforms[0].header.frame_id, topics::frame::kMap);
  EXPECT_EQ(tf.transforms[0].child_frame_id, "b/local_map");
  EXPECT_EQ(tf.transforms[1].header.frame_id, "b/local_map");
  EXPECT_EQ(tf.transforms[1].child_frame_id, "b/odom");
  EXPECT_EQ(tf.transforms[2].header.frame_id, "b/odom");
  EXPECT_EQ(tf.transforms[2].child_frame_id, "b/base_link");
  // Each frame has one parent (a tree), and the chain ends at the scan-matched pose.
  const Eigen::Isometry3d base = isometry(tf.transforms[0].transform) *
                                 isometry(tf.transforms[1].transform) *
                                 isometry(tf.transforms[2].transform);
  const grid::Pose2 want = map_in_global.compose(pose);
  EXPECT_NEAR(base.translation().x(), want.x, 1e-12);
  EXPECT_NEAR(base.translation().y(), want.y, 1e-12);
  const Eigen::Vector3d heading = base.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(heading.y(), heading.x()), want.theta, 1e-12);
  // odom → base_link is the odometry itself.
  EXPECT_NEAR(tf.transforms[2].transform.translation.x, 2.3, 1e-12);
  EXPECT_NEAR(tf.transforms[2].transform.translation.y, 0.6, 1e-12);
}

TEST(VehicleTopics, OdometryIsTheComposedPoseInOdomAndTheTwistInBaseLink) {
  const VehicleNames n{"a"};
  const topics::Odometry m =
      vehicle_odometry_message(n, {4.0, 1.0, 0.5}, {0.5, 0.01, 0.02}, 0.1, {7, 500'000'000});
  EXPECT_EQ(n.odom, "/a/odom");
  EXPECT_EQ(m.header.frame_id, "a/odom");
  EXPECT_EQ(m.child_frame_id, "a/base_link");
  EXPECT_EQ(m.header.stamp.sec, 7);
  EXPECT_EQ(m.pose.pose.position.x, 4.0);
  EXPECT_EQ(m.pose.pose.position.y, 1.0);
  EXPECT_NEAR(2.0 * std::atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w), 0.5, 1e-12);
  EXPECT_NEAR(m.twist.twist.linear.x, 5.0, 1e-12);
  EXPECT_NEAR(m.twist.twist.linear.y, 0.1, 1e-12);
  EXPECT_NEAR(m.twist.twist.angular.z, 0.2, 1e-12);
  // No time since the last increment (the first): no speed rather than a division by zero.
  const topics::Odometry first = vehicle_odometry_message(n, {}, {0.5, 0.0, 0.0}, 0.0, {0, 0});
  EXPECT_EQ(first.twist.twist.linear.x, 0.0);
}

TEST(VehicleTopics, AGpsFixIsANavSatFixOnTheDatumsPlaneAndBack) {
  const grid::LocalTangentPlane plane{{48.837, 2.104, 120.0}};
  const topics::NavSatFix m =
      gps_fix_message({35.5, -12.25}, 7.0, plane, {3, 200'000'000}, "a/base_link");
  EXPECT_EQ(m.header.frame_id, "a/base_link");
  EXPECT_EQ(m.status.status, topics::NavSatStatus::kStatusFix);
  EXPECT_EQ(m.status.service, topics::NavSatStatus::kServiceGps);
  // East is +longitude, south of the datum is −latitude; a metre is ~1e-5 degree here.
  EXPECT_GT(m.longitude, 2.104);
  EXPECT_LT(m.latitude, 48.837);
  EXPECT_NEAR(m.latitude, 48.837 - 12.25 / 111'200.0, 1e-6);
  EXPECT_NEAR(m.altitude, 120.0, 1e-3);
  EXPECT_EQ(m.position_covariance_type, topics::NavSatFix::kCovarianceDiagonalKnown);
  EXPECT_EQ(m.position_covariance[0], 49.0);
  EXPECT_EQ(m.position_covariance[4], 49.0);
  EXPECT_EQ(m.position_covariance[1], 0.0);
  const Eigen::Vector2d back = fix_east_north(m, plane);
  EXPECT_NEAR(back.x(), 35.5, 1e-8);
  EXPECT_NEAR(back.y(), -12.25, 1e-8);
}

}  // namespace
}  // namespace vergence::coop
