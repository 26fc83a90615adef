// The physical stereo head of the simulated robot: its true geometry and cameras, from which
// the renderer places the two cameras for an exposure. This is the world's truth; the host's
// belief about the head (host/vision HeadModel) is loaded separately and may differ (a
// miscalibrated host is a scenario, not a bug). Both read config/robot/head-geometry.yaml's
// keys. The kinematic chain is the one documented in docs/vision.md (pan about the robot's
// vertical axis, elevation about the pan frame's x axis, vergence about each eye's vertical
// axis, with offsets between the axes).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace vergence::world {

struct Intrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 500.0;
  double fy_px = 500.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  double k1 = 0.0;  // radial distortion (OpenCV's k1, k2); tangential terms are not simulated
  double k2 = 0.0;
};

struct RigJoints {
  double pan_rad = 0.0;
  double elevation_rad = 0.0;
  double vergence_left_rad = 0.0;
  double vergence_right_rad = 0.0;
};

// Ground pose of the robot in W: (x, z) and heading phi from +z towards +x.
struct GroundPose {
  double x_m = 0.0;
  double z_m = 0.0;
  double heading_rad = 0.0;
  Eigen::Isometry3d transform() const;  // robot frame -> W
};

struct HeadRig {
  double interocular_m = 0.180;
  double head_height_m = 1.305;
  Eigen::Vector3d pan_axis_offset_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d elevation_offset_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vergence_offset_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d optical_centre_offset_m = Eigen::Vector3d::Zero();
  Intrinsics left;
  Intrinsics right;

  // Camera (x right, y down, z forward) -> robot frame, for each eye.
  Eigen::Isometry3d left_in_robot(const RigJoints& q) const;
  Eigen::Isometry3d right_in_robot(const RigJoints& q) const;
};

// Reads the head-geometry YAML (OpenCV FileStorage; keys in docs/vision.md). Only k1 and k2
// of the distortion vectors are used. Throws WorldError.
HeadRig load_head_rig(const std::string& path);

}  // namespace vergence::world
