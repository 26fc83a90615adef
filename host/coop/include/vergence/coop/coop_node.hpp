// One vehicle on the DDS bus: publishes its local grid (rt/<robot>/map), its global pose
// estimate with covariance (rt/<robot>/odom, nav_msgs/Odometry) and its moving objects
// (rt/<robot>/moving_objects), and reads the same topics of other vehicles. QoS as ROS 2 would
// set them: maps reliable + transient-local (a late joiner gets the last map), odometry
// reliable + volatile, objects best-effort. Every incoming sample is validated (messages.hpp);
// a bad one is logged and dropped, and counted.
//
// The node never blocks: take_*() return what has arrived. Network configuration comes from
// Cyclone's CYCLONEDDS_URI (the tests use tests/host/coop/cyclonedds-loopback.xml).
#pragma once

#include "vergence/coop/messages.hpp"

#include <dds/dds.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace vergence::coop {

struct CoopNodeOptions {
  std::string robot = "robot";  // topic prefix: rt/<robot>/...
  std::uint32_t domain_id = 0;
  ValidationLimits limits{};
};

struct DropCounts {
  std::uint64_t maps = 0;
  std::uint64_t poses = 0;
  std::uint64_t objects = 0;
};

// A DDS error with the call that failed and Cyclone's message.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CoopNode {
 public:
  explicit CoopNode(CoopNodeOptions options);
  ~CoopNode();
  CoopNode(const CoopNode&) = delete;
  CoopNode& operator=(const CoopNode&) = delete;

  void publish_map(const grid::OccupancyGrid& map, double stamp_s);
  // The pose of `child_frame` (default "<robot>/base_link": the vehicle; "<robot>/map" for its
  // local map frame) in the global frame "map".
  void publish_pose(const grid::Pose2& pose, const Eigen::Matrix3d& covariance, double stamp_s,
                    const std::string& child_frame = {});
  void publish_objects(const std::vector<grid::MovingObject>& objects, double stamp_s);

  // Starts reading another vehicle's topics.
  void subscribe(const std::string& other_robot);

  // Everything valid that arrived since the last call, per topic, oldest first; invalid samples
  // are logged, counted in drops() and left out.
  std::vector<StampedMap> take_maps();
  std::vector<StampedPose> take_poses();
  std::vector<StampedObjects> take_objects();
  // The same, as the messages arrived (copied into the stream's types, already checked): what a
  // recording keeps so that a replay converts them again with the same code.
  std::vector<topics::OccupancyGrid> take_map_messages();
  std::vector<topics::Odometry> take_pose_messages();
  std::vector<topics::MovingObjects> take_object_messages();
  const DropCounts& drops() const { return drops_; }

  // Number of matched remote readers of this node's map writer (for tests waiting on discovery).
  std::uint32_t map_subscribers() const;
  std::uint32_t map_publishers() const;
  // True when each of this node's three writers has a matched remote reader and each topic read
  // has a matched remote writer: nothing published from now on goes to nobody.
  bool peers_matched() const;
  // Blocks until data is available on a subscribed topic or `timeout_s` (wall time) has passed;
  // true when data is there. Discovery progress does not wake it.
  bool wait_for_data(double timeout_s);

  static std::string topic(const std::string& robot, const char* leaf) {
    return "rt/" + robot + "/" + leaf;
  }

 private:
  CoopNodeOptions options_;
  dds_entity_t participant_ = 0;
  dds_entity_t map_topic_ = 0;
  dds_entity_t pose_topic_ = 0;
  dds_entity_t objects_topic_ = 0;
  dds_entity_t map_writer_ = 0;
  dds_entity_t pose_writer_ = 0;
  dds_entity_t objects_writer_ = 0;
  std::vector<dds_entity_t> map_readers_;
  std::vector<dds_entity_t> pose_readers_;
  std::vector<dds_entity_t> objects_readers_;
  dds_entity_t waitset_ = 0;
  DropCounts drops_;
};

}  // namespace vergence::coop
