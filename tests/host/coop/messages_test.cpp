#include "vergence/coop/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vergence::coop {
namespace {

grid::OccupancyGrid sample_map() {
  grid::OccupancyGrid g(30, 20, 0.2, {-3.0, -2.0, 0.4});
  g.set_probability(4, 5, 0.9);
  g.set_probability(5, 5, 0.1);
  return g;
}

template <typename T, typename V>
const T& value(const V& v) {
  EXPECT_TRUE(std::holds_alternative<T>(v))
      << (std::holds_alternative<Rejected>(v) ? std::get<Rejected>(v).reason : "");
  return std::get<T>(v);
}

template <typename V>
std::string reason(const V& v) {
  return std::holds_alternative<Rejected>(v) ? std::get<Rejected>(v).reason : "";
}

TEST(CoopMessages, MapRoundTrip) {
  const auto g = sample_map();
  OccupancyGridMessage m;
  to_message(g, 12.25, "car1/map", m);
  EXPECT_EQ(m.msg.info.width, 30U);
  EXPECT_EQ(m.msg.data._length, 600U);
  EXPECT_EQ(m.msg.data._buffer[5 * 30 + 4], 90);
  EXPECT_EQ(m.msg.data._buffer[0], -1);
  const auto v = from_message(m.msg);
  const StampedMap& s = value<StampedMap>(v);
  EXPECT_NEAR(s.stamp_s, 12.25, 1e-9);
  EXPECT_EQ(s.frame_id, "car1/map");
  EXPECT_EQ(s.map.width(), 30);
  EXPECT_NEAR(s.map.resolution_m(), 0.2, 1e-6);
  EXPECT_NEAR(s.map.origin().theta, 0.4, 1e-9);
  EXPECT_NEAR(s.map.probability(4, 5), 0.9, 1e-3);
  EXPECT_FALSE(s.map.is_known(0, 0));
}

TEST(CoopMessages, BadMapsAreRejectedWithTheReason) {
  const auto g = sample_map();
  OccupancyGridMessage m;
  to_message(g, 1.0, "car1/map", m);
  auto bad = m.msg;
  bad.info.width = 31;  // data no longer matches
  EXPECT_NE(reason(from_message(bad)).find("data has 600 cells"), std::string::npos);
  bad = m.msg;
  bad.info.resolution = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(reason(from_message(bad)).find("resolution"), std::string::npos);
  bad = m.msg;
  bad.info.resolution = 0.0F;
  EXPECT_NE(reason(from_message(bad)).find("resolution"), std::string::npos);
  bad = m.msg;
  bad.info.width = 100000;
  bad.info.height = 100000;
  EXPECT_NE(reason(from_message(bad)).find("outside 1..4000"), std::string::npos);
  bad = m.msg;
  bad.info.origin.position.x = std::numeric_limits<double>::infinity();
  EXPECT_NE(reason(from_message(bad)).find("origin position"), std::string::npos);
  bad = m.msg;
  bad.info.origin.orientation = {0.7071, 0.0, 0.0, 0.7071};  // a roll: not planar
  EXPECT_NE(reason(from_message(bad)).find("rotation about Z"), std::string::npos);
  bad = m.msg;
  bad.info.origin.orientation = {0.0, 0.0, 0.0, 0.0};
  EXPECT_NE(reason(from_message(bad)).find("unit quaternion"), std::string::npos);
  std::vector<std::int8_t> cells = m.cells;
  cells[7] = 101;
  bad = m.msg;
  bad.data._buffer = cells.data();
  EXPECT_NE(reason(from_message(bad)).find("cell 7 = 101"), std::string::npos);
  bad = m.msg;
  bad.header.frame_id = nullptr;
  EXPECT_NE(reason(from_message(bad)).find("frame_id"), std::string::npos);
}

TEST(CoopMessages, PoseRoundTripKeepsThePlanarCovariance) {
  Eigen::Matrix3d cov;
  cov << 4.0, 0.5, 0.01, 0.5, 9.0, 0.02, 0.01, 0.02, 0.03;
  OdometryMessage m;
  to_message({10.0, -3.0, 2.5}, cov, 3.5, "map", "car1/base_link", m);
  EXPECT_DOUBLE_EQ(m.msg.pose.covariance[5 * 6 + 5], 0.03);
  EXPECT_DOUBLE_EQ(m.msg.pose.covariance[0 * 6 + 5], 0.01);
  const auto pv = from_message(m.msg);
  const StampedPose& p = value<StampedPose>(pv);
  EXPECT_NEAR(p.pose.theta, 2.5, 1e-12);
  EXPECT_TRUE(p.covariance.isApprox(cov));
  auto bad = m.msg;
  bad.pose.covariance[0] = std::nan("");
  EXPECT_NE(reason(from_message(bad)).find("covariance"), std::string::npos);
  bad = m.msg;
  bad.pose.covariance[7] = -1.0;
  EXPECT_NE(reason(from_message(bad)).find("negative variance"), std::string::npos);
  bad = m.msg;
  bad.pose.pose.position.y = 1e9;
  EXPECT_NE(reason(from_message(bad)).find("position"), std::string::npos);
}

TEST(CoopMessages, ObjectsRoundTripAndBounds) {
  grid::MovingObject o;
  o.centroid = {1.0, 2.0};
  o.min = {0.8, 1.7};
  o.max = {1.2, 2.3};
  o.points = 7;
  MovingObjectsMessage m;
  to_message({o, o}, 1.0, "car1/map", m);
  const auto sv = from_message(m.msg);
  const StampedObjects& s = value<StampedObjects>(sv);
  ASSERT_EQ(s.objects.size(), 2U);
  EXPECT_EQ(s.objects[1].points, 7);
  EXPECT_DOUBLE_EQ(s.objects[1].max.y(), 2.3);
  auto bad = m.msg;
  m.objects[1].min.x = 5.0;  // min > max
  EXPECT_NE(reason(from_message(bad)).find("object 1 has min > max"), std::string::npos);
  m.objects[1].min.x = std::nan("");
  EXPECT_NE(reason(from_message(bad)).find("object 1 not finite"), std::string::npos);
  ValidationLimits lim;
  lim.max_objects = 1;
  EXPECT_NE(reason(from_message(bad, lim)).find("at most 1"), std::string::npos);
}

}  // namespace
}  // namespace vergence::coop

namespace vergence::coop {
namespace {

// A recorded exchange is converted by the same code as the DDS sample it was copied from: the
// same map, pose and objects to the last bit, and the same refusals.
TEST(CoopMessages, AStreamCopyOfASampleConvertsToTheSameValues) {
  OccupancyGridMessage map;
  to_message(sample_map(), 3.7, "car1/map", map);
  const auto map_copied = to_stream(map.msg);
  const topics::OccupancyGrid& map_copy = value<topics::OccupancyGrid>(map_copied);
  EXPECT_EQ(map_copy.data.size(), 600U);
  EXPECT_EQ(map_copy.header.stamp.sec, map.msg.header.stamp.sec);
  EXPECT_EQ(map_copy.header.stamp.nanosec, map.msg.header.stamp.nanosec);
  const auto from_sample = from_message(map.msg);
  const auto from_copy = from_message(map_copy);
  const StampedMap& a = value<StampedMap>(from_sample);
  const StampedMap& b = value<StampedMap>(from_copy);
  EXPECT_EQ(a.stamp_s, b.stamp_s);
  EXPECT_EQ(a.map.origin().theta, b.map.origin().theta);
  EXPECT_EQ(a.map.log_odds_data(), b.map.log_odds_data());

  OdometryMessage pose;
  Eigen::Matrix3d cov;
  cov << 4.0, 0.1, 0.01, 0.1, 3.0, 0.02, 0.01, 0.02, 0.05;
  to_message(grid::Pose2{12.5, -3.25, 2.9}, cov, 8.1, "map", "car1/map", pose);
  const auto pose_copied = to_stream(pose.msg);
  const topics::Odometry& pose_copy = value<topics::Odometry>(pose_copied);
  EXPECT_EQ(pose_copy.child_frame_id, "car1/map");
  const auto pose_from_sample = from_message(pose.msg);
  const auto pose_from_copy = from_message(pose_copy);
  const StampedPose& p = value<StampedPose>(pose_from_sample);
  const StampedPose& q = value<StampedPose>(pose_from_copy);
  EXPECT_EQ(p.pose.x, q.pose.x);
  EXPECT_EQ(p.pose.theta, q.pose.theta);
  EXPECT_EQ(p.covariance, q.covariance);

  grid::MovingObject o;
  o.centroid = {1.0, 2.0};
  o.min = {0.5, 1.5};
  o.max = {1.5, 2.5};
  o.points = 7;
  MovingObjectsMessage objects;
  to_message({o}, 8.1, "car1/map", objects);
  const topics::MovingObjects objects_copy = value<topics::MovingObjects>(to_stream(objects.msg));
  ASSERT_EQ(objects_copy.objects.size(), 1U);
  EXPECT_EQ(objects_copy.objects[0].points, 7U);
  const auto objects_converted = from_message(objects_copy);
  const StampedObjects& s = value<StampedObjects>(objects_converted);
  ASSERT_EQ(s.objects.size(), 1U);
  EXPECT_EQ(s.objects[0].max, o.max);

  // A recording's damaged copy is refused with the reason a DDS sample would get.
  topics::OccupancyGrid bad = map_copy;
  bad.data.pop_back();
  EXPECT_NE(reason(from_message(bad)).find("data has 599 cells"), std::string::npos);
  bad = map_copy;
  bad.data[7] = 101;
  EXPECT_NE(reason(from_message(bad)).find("cell 7 = 101"), std::string::npos);
  topics::Odometry bad_pose = pose_copy;
  bad_pose.pose.covariance[0] = -1.0;
  EXPECT_NE(reason(from_message(bad_pose)).find("negative variance"), std::string::npos);
  topics::MovingObjects bad_objects = objects_copy;
  bad_objects.objects[0].min.x = 9.0;
  EXPECT_NE(reason(from_message(bad_objects)).find("min > max"), std::string::npos);
}

TEST(CoopMessages, ASampleThatCannotBeCopiedIsRefused) {
  OccupancyGridMessage map;
  to_message(sample_map(), 1.0, "car1/map", map);
  auto bad = map.msg;
  bad.data._buffer = nullptr;
  EXPECT_NE(reason(to_stream(bad)).find("data has 600 cells"), std::string::npos);
  bad = map.msg;
  bad.info.width = 100000;
  EXPECT_NE(reason(to_stream(bad)).find("outside 1..4000"), std::string::npos);
  MovingObjectsMessage objects;
  to_message({}, 1.0, "car1/map", objects);
  auto bad_objects = objects.msg;
  bad_objects.objects._length = 3;
  EXPECT_NE(reason(to_stream(bad_objects)).find("no data for 3 objects"), std::string::npos);
}

}  // namespace
}  // namespace vergence::coop
