// A vehicle's link to the other vehicle (vehicle.hpp): what it publishes to it every exchange
// period, and what it takes from it. On the road the link is DDS (DdsPeerLink, a CoopNode); in a
// replay it is the recording of what arrived (vehicle_log.hpp: ReplayPeerLink). What is taken is
// kept as the messages arrived, in the stream's types, so that a recording holds them exactly and
// a replay converts them with the same code as the live run.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/coop/coop_node.hpp"
#include "vergence/grid/moving_objects.hpp"
#include "vergence/grid/occupancy_grid.hpp"
#include "vergence/grid/pose2.hpp"
#include "vergence/topics/ros_messages.hpp"
#include "vergence/topics/vergence_messages.hpp"

namespace vergence::coop {

// Every valid sample taken from the other vehicle in one exchange, oldest first per topic.
struct PeerSamples {
  std::vector<topics::OccupancyGrid> maps;
  std::vector<topics::Odometry> poses;  // its own pose and its local map frame's, in "map"
  std::vector<topics::MovingObjects> objects;
};

class PeerLink {
 public:
  virtual ~PeerLink() = default;
  // Waits until the other vehicle is there (every topic matched both ways). Returns early when
  // `stop` says so. Throws std::runtime_error when it does not appear in time.
  virtual void connect(const std::function<bool()>& stop) = 0;
  virtual void publish_map(const grid::OccupancyGrid& map, double stamp_s) = 0;
  // The pose of `child_frame` (empty: the vehicle's base_link) in the global frame "map".
  virtual void publish_pose(const grid::Pose2& pose, const Eigen::Matrix3d& covariance,
                            double stamp_s, const std::string& child_frame) = 0;
  virtual void publish_objects(const std::vector<grid::MovingObject>& objects, double stamp_s) = 0;
  // The other's messages of exchange time t: waits for its map-frame pose and, when
  // `map_expected`, its map; its objects (best effort) get a short grace once the rest is there.
  // Returns everything taken meanwhile, or std::nullopt when `stop` ended the wait (a replay: the
  // recording ends there). Throws std::runtime_error when the other stops answering.
  virtual std::optional<PeerSamples> receive(double t, bool map_expected,
                                             const std::function<bool()>& stop) = 0;
  // Invalid samples dropped so far.
  virtual DropCounts drops() const = 0;
  // The other vehicle's robot name (its topics' prefix), as its frames carry it.
  virtual const std::string& other_robot() const = 0;
  // This vehicle's robot name.
  virtual const std::string& robot() const = 0;
};

struct DdsPeerLinkOptions {
  std::string robot;        // this vehicle's DDS robot name (topics rt/<robot>/...)
  std::string other_robot;  // the other's
  std::uint32_t domain_id = 0;
  double timeout_s = 60.0;  // wall time to wait for the other to appear and to answer
};

// The link over Cyclone DDS (coop_node.hpp for topics, QoS and validation).
std::unique_ptr<PeerLink> make_dds_peer_link(const DdsPeerLinkOptions& options);

}  // namespace vergence::coop
