// A laser log (grid/laser_log.hpp) from the messages of a recording: sensor_msgs/LaserScan as the
// scans, nav_msgs/Odometry as the odometry and sensor_msgs/NavSatFix as the GPS, so that
// `vergence grid slam` runs on an MCAP file as on a CARMEN log — the recordings of the grid
// vehicles, or a ROS 2 bag of anyone's robot (docs/grid.md).
#pragma once

#include <string>
#include <vector>

#include "vergence/grid/laser_log.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::coop {

struct LogTopics {
  // Empty: the first topic of the type the messages hold (a vehicle's own /<name>/scan and
  // /<name>/odom; /scan and /odom of a robot). Messages of other topics are counted only.
  std::string scan, odom, fix;
};

class LaserLogBuilder {
 public:
  LaserLogBuilder(std::string file, LogTopics topics = {});
  // Takes one message in the recording's order; a LaserScan whose shape is not a scan (no
  // beams, a non-finite or non-positive angle step or range) is skipped and counted.
  // /tf_static's transforms are kept for the laser's mount.
  void add(const topics::Message& message);
  // The log; throws grid::LaserLogError naming the file when it holds no LaserScan (with the
  // topics it holds) or not on the topic asked for. The scans' laser_in_robot is the chain of
  // /tf_static transforms from the odometry's child frame (its base) to the scans' frame,
  // projected on the ground (x, y, yaw), where the recording has one.
  grid::LaserLog finish();

 private:
  grid::LaserLog log_;
  LogTopics topics_;
  std::string laser_frame_;  // the first scan's header.frame_id
  std::string base_frame_;   // the first odometry's child_frame_id
  std::vector<topics::TransformStamped> static_transforms_;
};

}  // namespace vergence::coop
