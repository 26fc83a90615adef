// The laser log of a recording (coop/log_topics.hpp): the laser's mount from /tf_static.
#include "vergence/coop/log_topics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "vergence/topics/convert.hpp"

namespace vergence::coop {
namespace {

template <class T>
topics::Message message(const std::string& topic, double t, T content) {
  topics::Message m;
  m.topic = topic;
  m.stamp = topics::Time::from_seconds(t);
  m.payload = std::make_shared<const topics::Payload>(std::move(content));
  return m;
}

topics::TransformStamped transform(const std::string& parent, const std::string& child, double x,
                                   double y, double yaw) {
  topics::TransformStamped t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation = {x, y, 0.3};
  t.transform.rotation = topics::yaw_quaternion(yaw);
  return t;
}

// A recording as a ROS 2 robot makes it: /tf_static first, then odometry and scans.
LaserLogBuilder robot(const std::vector<topics::TransformStamped>& statics) {
  LaserLogBuilder b{"robot.mcap"};
  b.add(message("/tf_static", 0.0, topics::TFMessage{statics}));
  for (int k = 0; k < 3; ++k) {
    topics::Odometry o;
    o.header.stamp = topics::Time::from_seconds(0.1 * k);
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.pose.pose.position.x = 0.5 * k;
    o.pose.pose.orientation = topics::yaw_quaternion(0.0);
    b.add(message("/odom", 0.1 * k, o));
    topics::LaserScan s;
    s.header.stamp = topics::Time::from_seconds(0.1 * k);
    s.header.frame_id = "laser";
    s.angle_min = -1.0F;
    s.angle_increment = 0.01F;
    s.range_max = 30.0F;
    s.ranges.assign(201, 5.0F);
    b.add(message("/scan", 0.1 * k, s));
  }
  return b;
}

TEST(LaserLogBuilder, TheLaserMountIsTheChainOfStaticTransformsFromTheBaseToTheScans) {
  // base_link → plate → laser, and a transform of another branch that is not on the way.
  LaserLogBuilder b = robot({transform("base_link", "plate", 1.0, 0.2, 0.1),
                             transform("base_link", "imu", -0.5, 0.0, 0.0),
                             transform("plate", "laser", 0.5, 0.0, 0.2)});
  const grid::LaserLog log = b.finish();
  ASSERT_EQ(log.scans.size(), 3U);
  EXPECT_EQ(log.mount_source, "/tf_static");
  for (const auto& s : log.scans) {
    EXPECT_NEAR(s.laser_in_robot.x, 1.0 + 0.5 * std::cos(0.1), 1e-9);
    EXPECT_NEAR(s.laser_in_robot.y, 0.2 + 0.5 * std::sin(0.1), 1e-9);
    EXPECT_NEAR(s.laser_in_robot.theta, 0.3, 1e-9);
  }
}

TEST(LaserLogBuilder, WithoutAChainTheLaserIsAtTheRobotsOrigin) {
  // The laser hangs off another tree (a frame the odometry does not know).
  LaserLogBuilder b = robot({transform("chassis", "laser", 1.0, 0.0, 0.0)});
  const grid::LaserLog log = b.finish();
  EXPECT_EQ(log.mount_source, "none");
  EXPECT_EQ(log.scans.front().laser_in_robot.x, 0.0);
  EXPECT_EQ(log.skipped, 0U);
}

TEST(LaserLogBuilder, ATransformThatIsNotFiniteIsSkippedAndCounted) {
  topics::TransformStamped bad = transform("base_link", "laser", 1.0, 0.0, 0.0);
  bad.transform.translation.x = std::numeric_limits<double>::quiet_NaN();
  topics::TransformStamped no_rotation = transform("base_link", "laser", 1.0, 0.0, 0.0);
  no_rotation.transform.rotation = {};
  no_rotation.transform.rotation.w = 0.0;
  LaserLogBuilder b = robot({bad, no_rotation});
  const grid::LaserLog log = b.finish();
  EXPECT_EQ(log.skipped, 2U);
  EXPECT_EQ(log.mount_source, "none");
  ASSERT_FALSE(log.skipped_examples.empty());
  EXPECT_NE(log.skipped_examples[0].find("base_link -> laser"), std::string::npos)
      << log.skipped_examples[0];
}

}  // namespace
}  // namespace vergence::coop
