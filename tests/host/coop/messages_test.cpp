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
