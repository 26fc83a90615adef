// From the paper's world frame W (x left, y up, z forward; the ground pose (x, z, φ) with φ from
// +z towards +x) into ROS's frames (REP-103: X forward, Y left, Z up; yaw counter-clockwise
// about Z): X = z_W, Y = x_W, Z = y_W, yaw = φ. The one place this permutation is written.
#pragma once

#include <optional>
#include <string_view>

#include "vergence/common/pose.hpp"
#include "vergence/topics/ros_messages.hpp"
#include "vergence/topics/vergence_messages.hpp"

namespace vergence::topics {

GroundPose to_message(const common::GroundPose& p);
common::GroundPose from_message(const GroundPose& p);

// A planar pose in a ROS frame (x, y, yaw about Z) as a 3D pose, and as a transform, on Z = 0.
Pose planar_pose(double x, double y, double yaw_rad);
Transform planar_transform(double x, double y, double yaw_rad);
// A row-major 3×3 covariance over (x, y, yaw) already in a ROS frame, as the 6×6 over
// (X, Y, Z, roll, pitch, yaw); the unobserved Z, roll and pitch rows and columns are 0.
Covariance6 planar_covariance(const Covariance3& x_y_yaw);

// A point of W in the ROS frame of the same origin.
Point ros_point(double x_w, double y_w, double z_w);
Point ros_point(const Point& w);
// The rotation about the vertical by `yaw_rad`.
Quaternion yaw_quaternion(double yaw_rad);
// The yaw of a rotation about the vertical only (what yaw_quaternion makes): 2·atan2(z, w), in
// (−2π, 2π]; not the yaw of a general rotation.
double yaw_of(const Quaternion& q);
// The ground pose as a 3D pose on the ground plane (Z = 0).
Pose ros_pose(const GroundPose& p);
// The covariance over (x, z, φ) as the 6×6 over (X, Y, Z, roll, pitch, yaw); the unobserved
// Z, roll and pitch rows and columns are 0.
Covariance6 ros_pose_covariance(const Covariance3& xz_phi);
// A feature's covariance in W, as the covariance of the same point in the ROS frame.
Covariance3 ros_point_covariance(const Covariance3& w);

// The filter's estimate of the robot as /slam/pose: frame map.
PoseWithCovarianceStamped pose_message(const ActiveStep& step);

// /tf for a step: map → odom (the correction the filter applies to the odometry) and
// odom → base_link (the odometry), both at the step's time.
TFMessage ground_transforms(const Time& stamp, const common::GroundPose& estimate,
                            const common::GroundPose& odometry);

// /odom: the odometry pose in odom, the twist in base_link (forward speed, yaw rate).
Odometry odometry_message(const Time& stamp, const common::GroundPose& odometry, double speed_mps,
                          double yaw_rate_rad_s);

// /slam/landmarks: per feature a sphere at its position, scaled and turned to its 3σ ellipsoid
// (namespace "features", marker id = feature id), and its label or "#id" as a text above it
// (namespace "labels"), all in map; the fixated feature (if any) in another colour. The first
// marker deletes all earlier ones, so a feature deleted from the map disappears from the view.
MarkerArray landmark_markers(const FeatureMap& map, std::optional<std::uint32_t> fixated);

}  // namespace vergence::topics
