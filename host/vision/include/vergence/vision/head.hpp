// Kinematics of the 4-axis stereo head (pan, elevation, left and right vergence) and the
// idealised head of Davison & Murray 2002 (section III-B).
//
// Robot frame: x left, y up, z forward (the world frame W's convention), origin on the ground
// under the robot's reference point. Joint angles (see the interfaces): pan positive to the
// left, elevation positive up, each vergence positive when that eye turns inwards.
//
// The chain, each step a translation then a rotation, all offsets zero for the idealised head:
//   robot --T(0,H,0)+pan_axis_offset, Ry(pan)--> pan frame
//         --T(elevation_offset), Rx(-elevation)--> elevation frame
//         --T(vergence_offset +- (I/2,0,0)), Ry(-+vergence)--> eye frame (left +, right -)
//         --T(optical_centre_offset), flip to (x right, y down, z forward)--> camera frame.
#pragma once

#include "vergence/common/pose.hpp"
#include "vergence/vision/camera.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace vergence::vision {

struct HeadGeometry {
  double interocular_m = 0.180;  // I: distance between the two vergence axes (Escher head)
  double head_height_m = 1.305;  // H: head centre above the ground (Escher head)
  // Pan joint origin relative to the head centre (0, H, 0), robot frame.
  Eigen::Vector3d pan_axis_offset_m = Eigen::Vector3d::Zero();
  // Elevation axis relative to the pan joint origin, pan frame.
  Eigen::Vector3d elevation_offset_m = Eigen::Vector3d::Zero();
  // Midpoint of the two vergence axes relative to the elevation axis, elevation frame.
  Eigen::Vector3d vergence_offset_m = Eigen::Vector3d::Zero();
  // Optical centre relative to its vergence axis, eye frame (x left, y up, z forward); the
  // x component is mirrored for the right eye so that the head stays symmetric.
  Eigen::Vector3d optical_centre_offset_m = Eigen::Vector3d::Zero();
};

// Head geometry plus the two cameras' intrinsics: what the host believes about its head.
struct HeadModel {
  HeadGeometry geometry;
  CameraModel left;
  CameraModel right;
};

// OpenCV FileStorage YAML (config/robot/head-geometry.yaml): interocular_m, head_height_m,
// pan_axis_offset_m, elevation_offset_m, vergence_offset_m, optical_centre_offset_m ([x,y,z]),
// image_width, image_height, camera_matrix_left/right, dist_coeffs_left/right.
HeadModel load_head_model(const std::string& path);
HeadModel parse_head_model(const std::string& text, const std::string& source);

struct CameraPoses {
  Eigen::Isometry3d left;   // camera -> robot frame
  Eigen::Isometry3d right;  // camera -> robot frame
};

// Forward kinematics: joint angles -> both cameras' poses in the robot frame.
CameraPoses camera_poses(const HeadGeometry& g, const common::HeadAngles& q);

// Every link of the head at joint angles q as its pose in the robot frame: after the pan
// rotation, after the elevation rotation, after each eye's vergence rotation, and the two
// cameras (exactly camera_poses'). For /tf.
struct HeadLinkPoses {
  Eigen::Isometry3d pan;
  Eigen::Isometry3d elevation;
  Eigen::Isometry3d left_vergence;
  Eigen::Isometry3d right_vergence;
  Eigen::Isometry3d left_camera;
  Eigen::Isometry3d right_camera;
};
HeadLinkPoses head_link_poses(const HeadGeometry& g, const common::HeadAngles& q);

// The head centre (0, H, 0) in the robot frame: origin of the idealised head's h vector.
Eigen::Vector3d head_centre(const HeadGeometry& g);

// Idealised measurement (alpha, e, gamma) of a point relative to the head centre (robot frame).
struct IdealAngles {
  double pan_rad = 0.0;
  double elevation_rad = 0.0;
  double vergence_rad = 0.0;
  Eigen::Vector3d vector() const { return {pan_rad, elevation_rad, vergence_rad}; }
};
IdealAngles ideal_angles(const Eigen::Vector3d& h, double interocular_m);
// Inverse: the point h relative to the head centre that gives these angles.
Eigen::Vector3d ideal_point(const IdealAngles& a, double interocular_m);

// Joint angles that fixate a point (robot frame): both optical axes through it. Exact for the
// idealised head; with offsets a Gauss-Newton refinement of the image-centre residuals.
common::HeadAngles fixate(const HeadGeometry& g, const Eigen::Vector3d& point_robot);

// The point closest to both rays (mid-point method), robot frame; nullopt when the rays are
// parallel or the point is behind either camera.
std::optional<Eigen::Vector3d> triangulate(const HeadModel& head, const common::HeadAngles& q,
                                           const Eigen::Vector2d& px_left,
                                           const Eigen::Vector2d& px_right);

// Projections of a robot-frame point into both images at joint angles q.
struct StereoProjection {
  std::optional<Eigen::Vector2d> left;
  std::optional<Eigen::Vector2d> right;
};
StereoProjection project(const HeadModel& head, const common::HeadAngles& q,
                         const Eigen::Vector3d& point_robot);

// Noise of the image positions and of the latched joint angles, from which the measurement
// noise is propagated.
struct MeasurementNoiseOptions {
  double image_sigma_px = 0.5;    // matching precision (sub-pixel NSSD)
  double joint_sigma_rad = 1e-4;  // encoder resolution of the latched angles
  // Floors on the reported standard deviations (Escher head, SceneLib: 0.002, 0.01, 0.002 rad
  // are its fixed SDs; the floors default lower so that the propagated values show through).
  double min_sigma_rad = 1e-4;
};

// The idealised measurement with its noise: what the EKF (host/slam) consumes.
struct IdealMeasurement {
  IdealAngles angles;
  Eigen::Vector3d sigma_rad = Eigen::Vector3d::Zero();   // SDs of (alpha, e, gamma); R = diag^2
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // full propagated covariance
  Eigen::Vector3d point_robot = Eigen::Vector3d::Zero();
};

// Matched image positions + the joint angles at exposure -> (alpha, e, gamma) and its noise,
// by triangulation with the real geometry and first-order propagation.
std::optional<IdealMeasurement> measure_ideal(const HeadModel& head, const common::HeadAngles& q,
                                              const Eigen::Vector2d& px_left,
                                              const Eigen::Vector2d& px_right,
                                              const MeasurementNoiseOptions& noise = {});

// Search ellipses: the measurement covariance S (over alpha, e, gamma) projected into each
// image at joint angles q around the predicted measurement (first order).
struct ImageEllipse {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_px2 = Eigen::Matrix2d::Identity();
};
struct StereoEllipses {
  ImageEllipse left;
  ImageEllipse right;
};
std::optional<StereoEllipses> project_innovation(const HeadModel& head, const common::HeadAngles& q,
                                                 const IdealAngles& predicted,
                                                 const Eigen::Matrix3d& S);

// Paper's visibility limits (SceneLib models_head.cc): the current viewing vector may differ
// from the one the feature was first seen along by a length ratio within [1/1.4, 1.4] and an
// angle of at most 45 degrees.
struct ViewpointLimits {
  double max_length_ratio = 1.4;
  double max_angle_rad = 0.7853981633974483;
};
struct ViewpointCheck {
  bool length_ok = true;
  bool angle_ok = true;
  double length_ratio = 1.0;
  double angle_rad = 0.0;
  bool ok() const { return length_ok && angle_ok; }
};
// Both vectors run from the viewpoint (head centre) to the feature, in the world frame.
ViewpointCheck check_viewpoint(const Eigen::Vector3d& view_original,
                               const Eigen::Vector3d& view_now, const ViewpointLimits& limits = {});

}  // namespace vergence::vision
