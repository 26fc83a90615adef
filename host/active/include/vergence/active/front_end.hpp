// What the active-vision policy needs of a robot, and nothing more: time, the base held still,
// odometry, the head (its angles, a saccade, how long one takes, the angles that fixate a
// point), and the cameras seen through what the policy asks of them (capture a frame; in the
// last frame, measure a feature, acquire a new one, learn a landmark's appearance). The
// appearance of each feature (its patch) is the front end's: the policy names features by id.
// host/app implements it over a RobotPort and host/vision; tests implement it with a few lines
// of geometry.
//
// Frames and units as in host/slam: the world frame W has x left, y up, z forward; the robot
// pose on the ground is (x, z, phi), phi from +z towards +x; the robot frame R has x left, y
// up, z forward; angles in radians, time in seconds of the robot's clock.
#pragma once

#include <functional>
#include <optional>

#include "vergence/common/pose.hpp"
#include "vergence/slam/types.hpp"

namespace vergence::active {

// A feature initialised in the last frames (acquire): its idealised head measurement
// (pan, elevation, vergence of the fixated point) and, in simulation, the scene point it is.
struct Acquisition {
  slam::Vec3 angles = slam::Vec3::Zero();
  std::optional<slam::Vec3> truth;
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;

  virtual double now_s() const = 0;
  // Lets time pass until t_s (the robot drives on as commanded).
  virtual void wait_until(double t_s) = 0;
  // Holds the base still (before a look that must not be taken on the move).
  virtual void stop() = 0;
  virtual common::GroundPose odometry() const = 0;

  // The head's angles from the latest telemetry.
  virtual common::HeadAngles head_angles() const = 0;
  // The joint angles that fixate a point given in the robot frame.
  virtual common::HeadAngles fixation_of(const slam::Vec3& point_in_robot) const = 0;
  // How long a saccade from `from` to `to` takes (the head controller's own planner and limits).
  virtual double saccade_duration(const common::HeadAngles& from,
                                  const common::HeadAngles& to) const = 0;
  // Commands a saccade; its planned duration, or nullopt if the head refused it (outside its
  // soft limits; the front end says why). What must end the run (a lost link, an e-stop, a
  // faulted axis) is thrown and passes through the policy untouched.
  virtual std::optional<double> saccade(const common::HeadAngles& target) = 0;

  // Captures a stereo frame; the calls below work on the last one captured.
  virtual void capture() = 0;
  // Searches for feature `id` where its predicted measurement h and innovation covariance S
  // put it; the measured (pan, elevation, vergence), or nullopt if it was not found.
  virtual std::optional<slam::Vec3> measure(slam::FeatureId id, const slam::Vec3& h,
                                            const slam::Mat3& S) = 0;
  // Initialises the strongest feature in the central `region_fraction` of the left image,
  // fixating it with `look` (which turns the head, waits for it and captures) until it
  // converges; nullopt if that failed. Its appearance is kept until adopt() or the next acquire.
  virtual std::optional<Acquisition> acquire(
      double region_fraction, const std::function<void(const common::HeadAngles&)>& look) = 0;
  // Gives the appearance of the last acquisition to the filter's new feature `id`.
  virtual void adopt(slam::FeatureId id) = 0;
  // Learns the appearance of landmark `id` (known: surveyed; else from the last frame) at the
  // projection of `point_in_robot` seen from `pose`; false if it is not in the image.
  virtual bool learn_appearance(slam::FeatureId id, const slam::PoseVector& pose,
                                const slam::Vec3& point_in_robot, bool known) = 0;
  // The feature left the map.
  virtual void forget(slam::FeatureId id) = 0;
};

}  // namespace vergence::active
