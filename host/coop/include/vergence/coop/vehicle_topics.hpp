// What a grid vehicle publishes onto the typed stream (docs/topics.md), built from the grid
// library's types. Topics are under the vehicle's name (/a/scan, ...); frames per vehicle:
// "<name>/local_map" (its local SLAM map, its start pose), "<name>/base_link", "<name>/laser";
// "map" is the global (GPS) frame both vehicles share. Coordinates are the grid library's and
// ROS's (X forward, Y left, θ counter-clockwise): no conversion.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "vergence/grid/geodesy.hpp"
#include "vergence/grid/moving_objects.hpp"
#include "vergence/grid/occupancy_grid.hpp"
#include "vergence/grid/pose2.hpp"
#include "vergence/topics/ros_messages.hpp"
#include "vergence/vision/sources.hpp"

namespace vergence::coop {

// Topic and frame names of vehicle `name`.
struct VehicleNames {
  explicit VehicleNames(const std::string& name);
  std::string scan, local_pose, global_pose, local_map, moving_objects;  // topics
  std::string step, merge, received_map, merged_map, summary;            // topics
  std::string input, peer_exchange;  // topics a replay reads (VehicleInput, PeerExchange)
  std::string odom, gps_fix;         // topics of the raw sensors (Odometry, NavSatFix)
  std::string local_map_frame, odom_frame, base_frame, laser_frame;  // frames
};

// The grid library's planar pose as geometry_msgs/Pose2D, and back (the same three numbers).
topics::Pose2D pose2d(const grid::Pose2& p);
grid::Pose2 from_pose2d(const topics::Pose2D& p);

// The grid as nav_msgs/OccupancyGrid: cells 0..100 (occupied percent), −1 unknown, row-major
// from the origin cell; the origin's pose with its yaw.
topics::OccupancyGrid occupancy_message(const grid::OccupancyGrid& map, const topics::Time& stamp,
                                        const std::string& frame);
// And back: the origin cell's pose (its yaw about Z), the grid at `resolution_m` (the message
// carries it as float32: a caller that knows the exact one gives it).
grid::Pose2 grid_origin(const topics::OccupancyGrid& m);
grid::OccupancyGrid grid_of(const topics::OccupancyGrid& m, double resolution_m);
// The message's grid as map_server files, `yaml_path` and its PGM beside it (grid::save_cells),
// at `resolution_m` or, without it, the message's own.
void save_map_files(const topics::OccupancyGrid& m, const std::filesystem::path& yaml_path,
                    double resolution_m);
void save_map_files(const topics::OccupancyGrid& m, const std::filesystem::path& yaml_path);

// A scan as sensor_msgs/LaserScan; a beam with no return is +inf (REP-117).
topics::LaserScan scan_message(const vision::LaserScan& scan, const std::string& frame);

// A planar pose with its 3×3 covariance over (x, y, θ) as a PoseWithCovarianceStamped.
topics::PoseWithCovarianceStamped planar_pose_message(const grid::Pose2& pose,
                                                      const Eigen::Matrix3d& covariance,
                                                      const topics::Time& stamp,
                                                      const std::string& frame);

// The moving objects as boxes (namespace "own": this vehicle's; "fused": after the other's were
// added; an object seen by both is orange), 1 m tall, all earlier markers deleted first.
topics::MarkerArray object_markers(const std::vector<grid::MovingObject>& own,
                                   const std::vector<grid::MovingObject>& fused,
                                   const topics::Time& stamp, const std::string& frame);

// /tf, REP-105's chain for each vehicle: map → <name>/local_map (the local map frame in the
// global frame), <name>/local_map → <name>/odom (the correction scan matching applies to the
// odometry) and <name>/odom → <name>/base_link (the dead-reckoned odometry): the three compose
// to the scan-matched pose in the global frame.
topics::TFMessage vehicle_transforms(const VehicleNames& names, const grid::Pose2& map_in_global,
                                     const grid::Pose2& pose, const grid::Pose2& odometry,
                                     const topics::Time& stamp);

// /<name>/odom: the dead-reckoned pose in <name>/odom (the odometry's increments composed from
// the start, where odom and local_map coincide), the twist in <name>/base_link (the last
// increment over its time dt_s; zero for none). The covariances are not estimated (zero).
topics::Odometry vehicle_odometry_message(const VehicleNames& names, const grid::Pose2& odometry,
                                          const grid::Pose2& increment, double dt_s,
                                          const topics::Time& stamp);

// /<name>/gps/fix: a fix of the global frame (x east, y north, m; REP-103) as NavSatFix on the
// datum's tangent plane, with the receiver's stated SD as a diagonal covariance. The simulated
// world is flat at the datum's height: the fix's altitude is that height (its variance the
// horizontal one: a receiver's vertical error is not smaller).
topics::NavSatFix gps_fix_message(const Eigen::Vector2d& east_north_m, double sigma_m,
                                  const grid::LocalTangentPlane& plane, const topics::Time& stamp,
                                  const std::string& frame);
// And back: the fix's east and north on `plane`, m.
Eigen::Vector2d fix_east_north(const topics::NavSatFix& fix, const grid::LocalTangentPlane& plane);

}  // namespace vergence::coop
