// Conversions between the library's types and the ROS 2 messages shared over DDS, and the
// validation of every incoming message (issue #10): sizes, resolution, finite values and bounded
// dimensions. A message that fails is reported with a reason and must be dropped.
#pragma once

#include "vergence/grid/moving_objects.hpp"
#include "vergence/grid/occupancy_grid.hpp"
#include "vergence/topics/ros_messages.hpp"
#include "vergence/topics/vergence_messages.hpp"

#include <vergence_coop.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace vergence::coop {

struct ValidationLimits {
  std::uint32_t max_cells_per_side = 4000;  // a local map is at most this many cells wide/high
  double min_resolution_m = 0.01;
  double max_resolution_m = 10.0;
  double max_abs_coordinate_m = 1e6;  // origins and positions
  std::uint32_t max_objects = 1000;
  std::size_t max_frame_id = 256;
};

// A message that was rejected: why, in words ("map: data has 10 cells, width × height = 12").
struct Rejected {
  std::string reason;
};

struct StampedPose {
  double stamp_s = 0.0;
  std::string frame_id;        // the frame the pose is in (the global frame: "map")
  std::string child_frame_id;  // the frame whose pose it is ("<robot>/base_link", ...)
  grid::Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // (x, y, yaw)
};

struct StampedObjects {
  double stamp_s = 0.0;
  std::string frame_id;
  std::vector<grid::MovingObject> objects;
};

struct StampedMap {
  double stamp_s = 0.0;
  std::string frame_id;
  grid::OccupancyGrid map;
};

// Validate and convert. The result holds the value or the reason for rejecting it. A message of
// the typed stream (a recorded exchange) and a DDS sample are checked and converted by the same
// code: a DDS sample is first copied into the stream's type (to_stream), field for field.
std::variant<StampedMap, Rejected> from_message(const topics::OccupancyGrid& msg,
                                                const ValidationLimits& limits = {});
std::variant<StampedPose, Rejected> from_message(const topics::Odometry& msg,
                                                 const ValidationLimits& limits = {});
std::variant<StampedObjects, Rejected> from_message(const topics::MovingObjects& msg,
                                                    const ValidationLimits& limits = {});
std::variant<StampedMap, Rejected> from_message(const nav_msgs_msg_dds__OccupancyGrid_& msg,
                                                const ValidationLimits& limits = {});
std::variant<StampedPose, Rejected> from_message(const nav_msgs_msg_dds__Odometry_& msg,
                                                 const ValidationLimits& limits = {});
std::variant<StampedObjects, Rejected> from_message(
    const vergence_msgs_msg_dds__MovingObjects_& msg, const ValidationLimits& limits = {});

// A DDS sample as the same message of the typed stream, every field copied as it is; refused
// (with the reason) only where it cannot be copied: a missing string or buffer, a frame id or a
// sequence longer than the limits allow.
std::variant<topics::OccupancyGrid, Rejected> to_stream(const nav_msgs_msg_dds__OccupancyGrid_& msg,
                                                        const ValidationLimits& limits = {});
std::variant<topics::Odometry, Rejected> to_stream(const nav_msgs_msg_dds__Odometry_& msg,
                                                   const ValidationLimits& limits = {});
std::variant<topics::MovingObjects, Rejected> to_stream(
    const vergence_msgs_msg_dds__MovingObjects_& msg, const ValidationLimits& limits = {});

// Outgoing messages own their buffers: these hold the storage the C structs point into.
struct OccupancyGridMessage {
  std::string frame_id;
  std::vector<std::int8_t> cells;
  nav_msgs_msg_dds__OccupancyGrid_ msg{};
};
struct OdometryMessage {
  std::string frame_id;
  std::string child_frame_id;
  nav_msgs_msg_dds__Odometry_ msg{};
};
struct MovingObjectsMessage {
  std::string frame_id;
  std::vector<vergence_msgs_msg_dds__MovingObject_> objects;
  vergence_msgs_msg_dds__MovingObjects_ msg{};
};

void to_message(const grid::OccupancyGrid& map, double stamp_s, const std::string& frame_id,
                OccupancyGridMessage& out);
void to_message(const grid::Pose2& pose, const Eigen::Matrix3d& covariance, double stamp_s,
                const std::string& frame_id, const std::string& child_frame_id,
                OdometryMessage& out);
void to_message(const std::vector<grid::MovingObject>& objects, double stamp_s,
                const std::string& frame_id, MovingObjectsMessage& out);

}  // namespace vergence::coop
