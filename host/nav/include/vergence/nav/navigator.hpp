// The navigator: waypoint following with a pure-pursuit steering law, a speed law, movement in
// steps or continuously, and obstacle rules on labelled landmarks (Davison & Murray 2002, §VI
// and §VIII). It steers on the current ESTIMATES of the robot pose and the landmarks, as the
// paper does; it never sees ground truth, a clock or a transport. Frames: see plan.hpp.
//
// Vehicle: a bicycle with wheelbase L, steering angle s and speed v,
//   phi' = v tan(s) / L,  x' = v sin(phi),  z' = v cos(phi),
// so positive steering turns towards +phi (left).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "vergence/common/pose.hpp"
#include "vergence/nav/plan.hpp"

namespace vergence::nav {

struct VehicleLimits {
  double wheelbase_m = 0.5;    // L, > 0
  double max_steer_rad = 0.5;  // |s| limit, in (0, pi/2)
  double max_speed_mps = 0.5;  // > 0; the plan's speed is capped by it
  // The vehicle may drive backwards. Then a target behind is turned to by reversing on the
  // opposite lock (a three-point turn) instead of a forward loop on full lock: a U-turn from the
  // middle of a corridor then sweeps about one turning radius R = L / tan(max_steer) to the side
  // instead of 2R (1.83 m with the defaults, more than the 2 m corridor allows).
  bool can_reverse = false;
};

// Tuning of the speed law and of the obstacle rules, with their defaults.
struct NavOptions {
  // Pure pursuit of the leg: the robot steers at the point lookahead_m beyond its projection on
  // the straight leg from the previous waypoint to the current one (the waypoint itself once
  // closer), so it follows the line between waypoints rather than bulging off it.
  double lookahead_m = 1.0;
  // Within this distance of the plan's final waypoint the speed falls linearly with the distance
  // (never below min_speed_fraction of the cruising speed), so the robot stops close to it.
  double slow_radius_m = 0.6;
  double min_speed_fraction = 0.2;
  // Heading error alpha: speed x max(turn_speed_fraction, cos alpha); a target more than
  // behind_rad off the heading is turned to on full lock at turn_speed_fraction of the speed.
  double turn_speed_fraction = 0.3;
  double behind_rad = 1.75;  // ~100 deg
  // can_reverse: reversing goes on until the target is within this bearing of the heading.
  double reverse_until_rad = 1.05;  // ~60 deg
  // A rule's landmark is considered when it lies within clearance_m + obstacle_band_m of the
  // straight line from the robot to its target.
  double obstacle_band_m = 1.0;
};

struct LandmarkEstimate {
  std::string label;
  double x_m = 0.0;
  double z_m = 0.0;
};

struct DriveCommand {
  double steer_rad = 0.0;
  double speed_mps = 0.0;          // negative: reversing (only with VehicleLimits::can_reverse)
  bool step_pause = false;         // kSteps: the robot should stand still now; resume() goes on
  bool finished = false;           // every lap's last waypoint reached: speed 0
  std::size_t waypoint_index = 0;  // index into plan.waypoints of the current target
  int lap = 0;                     // 0-based lap of the current target
  Waypoint
      target;  // the point steered at now: a rule's via point, the lookahead point, the waypoint
  std::string avoiding;  // label of the landmark whose rule shapes the path now, or empty
};

// Pure pursuit (Coulter 1992) aimed at the target itself: with alpha the bearing of the target
// relative to the heading (positive to the left) and d its distance, the arc through the target
// tangent to the heading has curvature k = 2 sin(alpha) / d, and the bicycle follows it with
//   s = atan(L k) = atan(2 L sin(alpha) / d),
// clamped to +-max_steer_rad. A target on the left gives positive steering. A target at (or
// within 1 mm of) the pose gives 0.
double steer_towards(const common::GroundPose& pose, const Waypoint& target,
                     const VehicleLimits& limits);

// Bearing of `target` relative to the heading of `pose`, in (-pi, pi], positive to the left.
double bearing_to(const common::GroundPose& pose, const Waypoint& target);

class Navigator {
 public:
  // Throws NavError for an unusable plan (see validate_plan) or limits.
  Navigator(Plan plan, VehicleLimits limits, NavOptions options = {});

  // One control step, given the current estimate of the robot pose and of the labelled
  // landmarks (those not in any rule are ignored).
  //  * The current waypoint is reached within arrive_tolerance_m, or when passed: the robot's
  //    projection on the segment from the previous waypoint (the start pose for the first one)
  //    lies beyond it, so a near miss does not make the robot circle back. After the last
  //    waypoint the next lap starts from the first; after the last lap the command is finished.
  //  * Steering: pure pursuit (steer_towards) of the lookahead point on the leg
  //    (NavOptions::lookahead_m); a point more than NavOptions::behind_rad off the heading is
  //    turned to on full lock, forwards at low speed, or (VehicleLimits::can_reverse) backwards
  //    on the opposite lock until it is within reverse_until_rad. Speed: the plan's (capped by the
  //    vehicle), x max(0.3, cos alpha), slower within slow_radius_m of the final waypoint
  //    (NavOptions).
  //  * Obstacle rules: of the rules whose landmark lies ahead, before the target and near the
  //    line to it (NavOptions::obstacle_band_m), and which that line would pass on the wrong side
  //    or closer than clearance_m, the nearest along the line wins; the robot steers at the via
  //    point landmark + clearance_m * n, n the unit normal of the line towards the side to keep
  //    to. The via point is dropped once the landmark is passed along the line.
  //  * kSteps: the distance between successive estimates is summed; once it reaches step_m the
  //    command is step_pause (speed 0) until resume().
  DriveCommand update(const common::GroundPose& estimate,
                      std::span<const LandmarkEstimate> landmarks);

  // Ends a step pause; the next step is counted from the next update.
  void resume();

  bool finished() const { return finished_; }
  bool paused() const { return paused_; }
  const Plan& plan() const { return plan_; }
  const VehicleLimits& limits() const { return limits_; }

 private:
  // Moves to the next waypoint (and lap) while the current one is reached.
  void advance(const Waypoint& position);
  // The rule's via point to steer at now, if any.
  std::optional<std::pair<Waypoint, std::string>> via_point(
      const Waypoint& position, const Waypoint& goal,
      std::span<const LandmarkEstimate> landmarks) const;
  // The pure-pursuit point on the current leg.
  Waypoint lookahead_point(const Waypoint& position) const;
  double speed_for(double alpha_rad, const Waypoint& position) const;
  bool on_final_leg() const;

  Plan plan_;
  VehicleLimits limits_;
  NavOptions options_;
  std::size_t index_ = 0;
  int lap_ = 0;
  bool finished_ = false;
  bool paused_ = false;
  bool reversing_ = false;
  std::optional<Waypoint> leg_start_;  // start of the current leg (previous waypoint or start)
  std::optional<Waypoint> last_position_;
  double travelled_since_pause_m_ = 0.0;
};

}  // namespace vergence::nav
