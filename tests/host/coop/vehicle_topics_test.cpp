// What a grid vehicle puts on the typed stream, message by message.
#include "vergence/coop/vehicle_topics.hpp"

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

TEST(VehicleTopics, TheTransformsChainTheGlobalFrameToTheVehicle) {
  const VehicleNames n{"b"};
  const grid::Pose2 map_in_global{10.0, -5.0, 0.3};
  const grid::Pose2 pose{2.0, 1.0, -0.2};
  const topics::TFMessage tf = vehicle_transforms(n, map_in_global, pose, {3, 0});
  ASSERT_EQ(tf.transforms.size(), 2U);
  EXPECT_EQ(tf.transforms[0].header.frame_id, topics::frame::kMap);
  EXPECT_EQ(tf.transforms[0].child_frame_id, "b/local_map");
  EXPECT_EQ(tf.transforms[1].header.frame_id, "b/local_map");
  EXPECT_EQ(tf.transforms[1].child_frame_id, "b/base_link");
  const auto iso = [](const topics::Transform& t) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translate(Eigen::Vector3d{t.translation.x, t.translation.y, t.translation.z});
    m.rotate(Eigen::Quaterniond{t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z});
    return m;
  };
  const Eigen::Isometry3d base = iso(tf.transforms[0].transform) * iso(tf.transforms[1].transform);
  const grid::Pose2 want = map_in_global.compose(pose);
  EXPECT_NEAR(base.translation().x(), want.x, 1e-12);
  EXPECT_NEAR(base.translation().y(), want.y, 1e-12);
}

}  // namespace
}  // namespace vergence::coop
