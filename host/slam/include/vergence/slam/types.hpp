// Common types of the SLAM library: the robot pose vector, 3D points, and the result a motion
// model hands to the filter. Frames and units: see docs/slam.md ("Frames and units").
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "vergence/common/angles.hpp"

namespace vergence::slam {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Robot pose on the ground plane of the world frame W, stored as (x_m, z_m, phi_rad):
/// x to the left, z forward at the start, phi the heading measured from +z towards +x
/// (counter-clockwise seen from above). The robot's forward direction is (sin phi, cos phi).
using PoseVector = Eigen::Vector3d;

/// Indices into a PoseVector.
inline constexpr int kPoseX = 0;
inline constexpr int kPoseZ = 1;
inline constexpr int kPosePhi = 2;

/// Dimensions of the state partitions: robot (x, z, phi), point feature (X, Y, Z) in W.
inline constexpr int kRobotDim = 3;
inline constexpr int kFeatureDim = 3;
inline constexpr int kMeasurementDim = 3;

/// Stable identifier of a feature in the map; never reused within one filter.
using FeatureId = std::uint32_t;

/// One prediction step as a motion model linearised it: the predicted robot pose, the Jacobian
/// F = d(pose')/d(pose) and the process noise Q (3x3, from the control noise, Q = G U G^T).
/// The filter needs nothing else, which is what keeps it independent of the vehicle.
struct MotionStep {
  PoseVector pose = PoseVector::Zero();
  Mat3 F = Mat3::Identity();
  Mat3 Q = Mat3::Zero();
};

/// The wrap to (−π, π] of every host library (vergence/common/angles.hpp).
using common::wrap_angle;

}  // namespace vergence::slam
