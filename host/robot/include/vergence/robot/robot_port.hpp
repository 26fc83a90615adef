// What the active-SLAM pipeline needs of a robot: time, the head (saccades, its angles, its
// limits), the base (steering and speed), odometry, and stereo frames with the head angles the
// firmware latched at the trigger. The simulation (sim_robot.hpp: vergence-hil's firmware core
// and plant in lockstep, the world renderer as the cameras) implements it; so does a real robot
// (a headlink client on CAN/USB/serial and VideoCapture cameras). The pipeline sees no other
// difference.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

#include "vergence/common/pose.hpp"
#include "vergence/vision/head.hpp"
#include "vergence/vision/sources.hpp"

namespace vergence::robot {

// Planner limits of one head axis as the head controller reports them (its parameters).
struct AxisLimits {
  double max_velocity_rad_s = 0.0;
  double max_accel_rad_s2 = 0.0;
};

struct HeadLimits {
  AxisLimits pan, elevation, vergence;
  double servo_rate_hz = 10000.0;
};

// Thrown by a RobotPort's motion commands (drive, saccade) while the robot's e-stop is engaged:
// the head controller has already been quick-stopped (EstopGuard). run_pipeline ends the run
// there, outputs and all.
class EmergencyStop : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown by RobotPort::capture() when the camera source has no more frames (a video file or an
// image sequence at its end). run_pipeline ends the run there, as at the end of its plan.
class CamerasEnded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown by a RobotPort when the link to the head controller is lost: nothing arrived from the
// node for the robot's link timeout (the node, its power or the cable is gone, or the transport
// reports it down). run_pipeline ends the run there, outputs and all, and records when
// (RunRecord::head_link_lost_at_s); the message says where, when and for how long.
class LinkLost : public std::runtime_error {
 public:
  LinkLost(const std::string& message, double at_s, double silent_s)
      : std::runtime_error{message}, at_s_{at_s}, silent_s_{silent_s} {}
  double at_s() const { return at_s_; }          // robot time of the loss (now_s())
  double silent_s() const { return silent_s_; }  // how long nothing had arrived

 private:
  double at_s_;
  double silent_s_;
};

// Thrown by a robot whose head controller has latched a fault on a head axis during the run
// (the axis no longer moves: every saccade would be refused "faulted"). The run ends with
// what it knew (RunRecord::head_faulted_at_s); the message names the axes and the faults.
class HeadFaulted : public std::runtime_error {
 public:
  HeadFaulted(const std::string& message, double at_s) : std::runtime_error{message}, at_s_{at_s} {}
  double at_s() const { return at_s_; }  // robot time at which the fault was seen (now_s())

 private:
  double at_s_;
};

class RobotPort {
 public:
  virtual ~RobotPort() = default;

  // Time of the robot (simulated, or the steady clock since start), seconds.
  virtual double now_s() const = 0;
  // Lets time pass until t_s (simulation: advances the emulator; robot: sleeps).
  virtual void wait_until(double t_s) = 0;

  virtual HeadLimits head_limits() = 0;
  // Commands a synchronised saccade of the head; returns its planned duration in seconds.
  virtual double saccade(const common::HeadAngles& target) = 0;
  // The head's angles from the latest telemetry.
  virtual common::HeadAngles head_angles() const = 0;

  // The base's wheelbase L (rear drive axle to the steered axle), as the head controller's
  // odometry has it (its parameter wheelbase_m): the navigator and the filter's lookahead use it.
  virtual double wheelbase_m() = 0;
  // Base: steering angle (rad, positive left) and drive speed (m/s).
  virtual void drive(double steering_rad, double speed_mps) = 0;
  virtual void stop() = 0;

  virtual common::GroundPose odometry() const = 0;

  // Triggers both cameras and returns the frame with the latched head angles. Throws
  // CamerasEnded at the end of a finite source.
  virtual vision::StereoFrame capture() = 0;

  // Simulation only: ground truth for the outputs (nullopt on a real robot).
  virtual std::optional<common::GroundPose> true_pose() const { return std::nullopt; }
  // The world point seen at a left-image pixel of the last capture (for the true map).
  virtual std::optional<Eigen::Vector3d> true_point_at_left(const Eigen::Vector2d&) const {
    return std::nullopt;
  }

  // Prior knowledge of a known landmark's appearance (§VII; SceneLib keeps a patch with each
  // known feature): the left image a survey of the world took from robot pose `from` with the
  // head at q. The simulation renders it from the scene; a robot without a landmark library
  // has none (nullopt), and the pipeline then learns the patch from its own camera.
  virtual std::optional<cv::Mat> surveyed_left_image(const common::GroundPose& /*from*/,
                                                     const common::HeadAngles& /*q*/) {
    return std::nullopt;
  }

  virtual std::string describe() const = 0;
};

}  // namespace vergence::robot
