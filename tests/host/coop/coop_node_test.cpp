#include "vergence/coop/coop_node.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <string>

namespace vergence::coop {
namespace {

// Loopback only: the config turns multicast off and lists 127.0.0.1 as the only peer. A domain
// id of our own keeps these tests apart from anything else on the machine.
class CoopNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string uri =
        std::string("file://") + VERGENCE_SOURCE_DIR + "/tests/host/coop/cyclonedds-loopback.xml";
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  static CoopNodeOptions options(const std::string& robot) {
    CoopNodeOptions o;
    o.robot = robot + "_" + std::to_string(::getpid());  // parallel ctest runs stay apart
    o.domain_id = 77;
    return o;
  }
};

// Waits (on DDS's waitset, not by sleeping) until `reader`-side data may be there.
template <typename Take>
auto wait_for(Take take, int max_rounds = 100) {
  auto got = take();
  dds_entity_t ws = dds_create_waitset(DDS_CYCLONEDDS_HANDLE);
  for (int i = 0; i < max_rounds && got.empty(); ++i) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(50));  // a bounded wait with no condition
    got = take();
  }
  dds_delete(ws);
  return got;
}

TEST_F(CoopNodeTest, MapPublishedBeforeTheSubscriberJoinsStillArrives) {
  CoopNode a(options("car_a"));
  grid::OccupancyGrid g(40, 30, 0.25, {-5.0, -3.75, 0.0});
  g.set_probability(10, 10, 0.95);
  a.publish_map(g, 2.0);  // transient local: kept for late joiners
  CoopNode b(options("car_b"));
  b.subscribe(options("car_a").robot);
  const auto maps = wait_for([&] { return b.take_maps(); });
  ASSERT_EQ(maps.size(), 1U);
  EXPECT_EQ(maps[0].map.width(), 40);
  EXPECT_GT(maps[0].map.probability(10, 10), 0.9);
  EXPECT_EQ(maps[0].frame_id, options("car_a").robot + "/map");
  EXPECT_EQ(b.drops().maps, 0U);
}

TEST_F(CoopNodeTest, PosesAndObjectsFlowAndBadSamplesAreDropped) {
  CoopNode a(options("veh_a"));
  CoopNode b(options("veh_b"));
  b.subscribe(options("veh_a").robot);
  // Wait for discovery of the map writer/reader pair, then publish.
  dds_entity_t ws = dds_create_waitset(DDS_CYCLONEDDS_HANDLE);
  for (int i = 0; i < 200 && (a.map_subscribers() == 0 || b.map_publishers() == 0); ++i) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(25));
  }
  dds_delete(ws);
  ASSERT_GT(a.map_subscribers(), 0U);
  a.publish_pose({1.0, 2.0, 0.5}, Eigen::Matrix3d::Identity(), 1.0);
  const auto poses = wait_for([&] { return b.take_poses(); });
  ASSERT_EQ(poses.size(), 1U);
  EXPECT_NEAR(poses[0].pose.theta, 0.5, 1e-12);

  grid::MovingObject o;
  o.centroid = {3.0, 4.0};
  o.min = {2.8, 3.8};
  o.max = {3.2, 4.2};
  o.points = 5;
  std::vector<StampedObjects> objects;
  // Best effort: a sample may be lost, so publish until one arrives (bounded).
  for (int i = 0; i < 20 && objects.empty(); ++i) {
    a.publish_objects({o}, 1.0 + i);
    objects = wait_for([&] { return b.take_objects(); }, 4);
  }
  ASSERT_FALSE(objects.empty());
  EXPECT_EQ(objects[0].objects.size(), 1U);

  // A bad map on the same topic (NaN resolution) from a foreign writer is dropped and counted.
  const dds_entity_t p = dds_create_participant(77, nullptr, nullptr);
  ASSERT_GT(p, 0);
  const dds_entity_t t =
      dds_create_topic(p, &nav_msgs_msg_dds__OccupancyGrid__desc,
                       CoopNode::topic(options("veh_a").robot, "map").c_str(), nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(w, 0);
  OccupancyGridMessage m;
  to_message(grid::OccupancyGrid(4, 4, 0.1), 1.0, "evil/map", m);
  m.msg.info.resolution = std::numeric_limits<float>::quiet_NaN();
  dds_entity_t ws2 = dds_create_waitset(DDS_CYCLONEDDS_HANDLE);
  for (int i = 0; i < 200 && b.map_publishers() < 2; ++i) {
    dds_waitset_wait(ws2, nullptr, 0, DDS_MSECS(25));
  }
  ASSERT_EQ(dds_write(w, &m.msg), DDS_RETCODE_OK);
  for (int i = 0; i < 200 && b.drops().maps == 0; ++i) {
    EXPECT_TRUE(b.take_maps().empty());
    dds_waitset_wait(ws2, nullptr, 0, DDS_MSECS(25));
  }
  dds_delete(ws2);
  EXPECT_EQ(b.drops().maps, 1U);
  dds_delete(p);
}

TEST_F(CoopNodeTest, TwoVehiclesMatchBothWaysThenWakeOnDataAndNameTheFrameOfEachPose) {
  // What a vehicle of `vergence run` relies on: it waits until everything it publishes has a
  // reader, then blocks on data rather than polling, and tells its two poses apart (the
  // vehicle's and its local map frame's) by child frame.
  CoopNode a(options("lock_a"));
  CoopNode b(options("lock_b"));
  EXPECT_FALSE(a.peers_matched());  // it reads nobody yet
  a.subscribe(options("lock_b").robot);
  b.subscribe(options("lock_a").robot);
  for (int i = 0; i < 400 && !(a.peers_matched() && b.peers_matched()); ++i)
    a.wait_for_data(0.025);
  ASSERT_TRUE(a.peers_matched());
  ASSERT_TRUE(b.peers_matched());
  EXPECT_FALSE(b.wait_for_data(0.05));  // nothing sent: it times out
  a.publish_pose({1.0, 2.0, 0.1}, Eigen::Matrix3d::Identity(), 3.0);
  a.publish_pose({-4.0, 5.0, 0.2}, Eigen::Matrix3d::Identity(), 3.0,
                 options("lock_a").robot + "/map");
  std::vector<StampedPose> poses;
  for (int i = 0; i < 100 && poses.size() < 2; ++i) {
    if (b.wait_for_data(0.1)) {
      for (auto& p : b.take_poses())
        poses.push_back(p);
    }
  }
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[0].child_frame_id, options("lock_a").robot + "/base_link");
  EXPECT_EQ(poses[1].child_frame_id, options("lock_a").robot + "/map");
  EXPECT_NEAR(poses[1].pose.x, -4.0, 1e-12);
  EXPECT_EQ(poses[1].frame_id, "map");
}

}  // namespace
}  // namespace vergence::coop
