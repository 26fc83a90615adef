// The two small value types the host libraries pass between them: the robot's pose on the ground
// and the head's four joint angles. One definition each, so that the navigator, the active
// mapper, the vision, the robot ports and the outputs agree without conversions.
#pragma once

namespace vergence::common {

/// A pose on the ground in the paper's frame convention (docs/slam.md): position (x, z) in
/// metres, heading φ in radians measured from +z towards +x. The robot's true and estimated pose,
/// the navigator's input and the integrated odometry the head controller reports (then in its
/// own frame, its start pose at boot) are all GroundPoses.
struct GroundPose {
  double x_m = 0.0;
  double z_m = 0.0;
  double phi_rad = 0.0;
};

/// The four joint angles of the stereo head, in radians.
struct HeadAngles {
  double pan_rad = 0.0;
  double elevation_rad = 0.0;
  double vergence_left_rad = 0.0;
  double vergence_right_rad = 0.0;
};

}  // namespace vergence::common
