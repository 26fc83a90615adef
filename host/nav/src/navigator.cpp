// Waypoint following, the speed law, steps and obstacle rules (Davison & Murray 2002, §VI and
// §VIII). Geometry on the ground plane (x, z) of W; see plan.hpp for the frame.
#include "vergence/nav/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vergence/slam/types.hpp"

namespace vergence::nav {

namespace {

struct Vec {
  double x = 0.0;
  double z = 0.0;
};

Vec operator-(const Waypoint& a, const Waypoint& b) {
  return {a.x_m - b.x_m, a.z_m - b.z_m};
}
double dot(const Vec& a, const Vec& b) {
  return a.x * b.x + a.z * b.z;
}
double norm(const Vec& a) {
  return std::hypot(a.x, a.z);
}
// The direction 90 degrees counter-clockwise from `a` seen from above: the left of a traveller
// going along `a` (forward (sin phi, cos phi) has left (cos phi, -sin phi)).
Vec left_of(const Vec& a) {
  return {a.z, -a.x};
}

Waypoint position_of(const common::GroundPose& pose) {
  return {pose.x_m, pose.z_m};
}

constexpr double kTinyM = 1e-3;

void check_limits(const VehicleLimits& limits, const NavOptions& options,
                  const std::string& source) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(limits.wheelbase_m)) {
    throw NavError(source, 0, "wheelbase_m", "expected a finite number > 0");
  }
  if (!positive(limits.max_steer_rad) || limits.max_steer_rad >= std::numbers::pi / 2.0) {
    throw NavError(source, 0, "max_steer_rad", "expected a number in (0, pi/2)");
  }
  if (!positive(limits.max_speed_mps)) {
    throw NavError(source, 0, "max_speed_mps", "expected a finite number > 0");
  }
  if (!positive(options.lookahead_m) || !positive(options.slow_radius_m) ||
      !positive(options.min_speed_fraction) || !positive(options.turn_speed_fraction) ||
      !positive(options.behind_rad) || !positive(options.reverse_until_rad) ||
      options.reverse_until_rad > options.behind_rad || !std::isfinite(options.obstacle_band_m) ||
      options.obstacle_band_m < 0.0 || options.min_speed_fraction > 1.0 ||
      options.turn_speed_fraction > 1.0) {
    throw NavError(source, 0, "options", "expected positive finite tuning, fractions <= 1");
  }
}

}  // namespace

double bearing_to(const common::GroundPose& pose, const Waypoint& target) {
  const Vec d = target - position_of(pose);
  // The heading of the vector d is atan2(dx, dz) (from +z towards +x).
  return slam::wrap_angle(std::atan2(d.x, d.z) - pose.phi_rad);
}

double steer_towards(const common::GroundPose& pose, const Waypoint& target,
                     const VehicleLimits& limits) {
  const double d = norm(target - position_of(pose));
  if (!(d > kTinyM)) return 0.0;
  const double alpha = bearing_to(pose, target);
  const double s = std::atan(2.0 * limits.wheelbase_m * std::sin(alpha) / d);
  return std::clamp(s, -limits.max_steer_rad, limits.max_steer_rad);
}

Navigator::Navigator(Plan plan, VehicleLimits limits, NavOptions options)
    : plan_(std::move(plan)), limits_(limits), options_(options) {
  const std::string source = "plan '" + plan_.name + "'";
  validate_plan(plan_, source);
  check_limits(limits_, options_, source);
}

bool Navigator::on_final_leg() const {
  return lap_ + 1 == plan_.laps && index_ + 1 == plan_.waypoints.size();
}

void Navigator::advance(const Waypoint& position) {
  std::size_t reached_now = 0;
  while (!finished_) {
    const Waypoint& goal = plan_.waypoints[index_];
    const Vec to_robot = position - goal;
    bool reached = norm(to_robot) <= plan_.arrive_tolerance_m;
    if (!reached && leg_start_) {
      const Vec leg = goal - *leg_start_;
      const double length = norm(leg);
      // Passed: the projection on the leg lies beyond its end.
      reached = length > kTinyM && dot(to_robot, leg) > 0.0;
    }
    if (!reached) return;
    leg_start_ = goal;
    if (index_ + 1 < plan_.waypoints.size()) {
      ++index_;
    } else if (lap_ + 1 < plan_.laps) {
      index_ = 0;
      ++lap_;
    } else {
      finished_ = true;
    }
    // After the first reach the state (index, leg start) is a function of the waypoints alone;
    // once a whole lap more has been reached from the same position, every lap would be: done.
    // This bounds the loop to one lap whatever the plan's laps.
    if (++reached_now > plan_.waypoints.size() && !finished_) {
      lap_ = plan_.laps - 1;
      index_ = plan_.waypoints.size() - 1;
      leg_start_ = plan_.waypoints.size() > 1 ? plan_.waypoints[index_ - 1] : plan_.waypoints[0];
      finished_ = true;
    }
  }
}

std::optional<std::pair<Waypoint, std::string>> Navigator::via_point(
    const Waypoint& position, const Waypoint& goal,
    std::span<const LandmarkEstimate> landmarks) const {
  const Vec line = goal - position;
  const double length = norm(line);
  if (!(length > kTinyM)) return std::nullopt;
  const Vec u{line.x / length, line.z / length};
  const Vec left = left_of(u);
  std::optional<std::pair<Waypoint, std::string>> best;
  double best_along = 0.0;
  for (const ObstacleRule& rule : plan_.rules) {
    const auto it =
        std::find_if(landmarks.begin(), landmarks.end(),
                     [&](const LandmarkEstimate& l) { return l.label == rule.landmark; });
    if (it == landmarks.end() || !std::isfinite(it->x_m) || !std::isfinite(it->z_m)) continue;
    const Waypoint landmark{it->x_m, it->z_m};
    const Vec offset = landmark - position;
    const double along = dot(offset, u);
    const double lateral = dot(offset, left);  // > 0: the landmark is left of the line
    // Ahead, before the target, and near the line.
    if (along <= 0.0 || along >= length) continue;
    if (std::abs(lateral) > rule.clearance_m + options_.obstacle_band_m) continue;
    // Keeping left of A means A on the robot's right: lateral <= -clearance is already fine.
    const double sign = rule.side == Side::left ? 1.0 : -1.0;
    if (-sign * lateral >= rule.clearance_m) continue;
    if (best && along >= best_along) continue;
    // The via point is on the required side of A as seen along the line: A + c n.
    const Waypoint via{landmark.x_m + sign * rule.clearance_m * left.x,
                       landmark.z_m + sign * rule.clearance_m * left.z};
    best = std::make_pair(via, rule.landmark);
    best_along = along;
  }
  return best;
}

Waypoint Navigator::lookahead_point(const Waypoint& position) const {
  const Waypoint& goal = plan_.waypoints[index_];
  if (!leg_start_) return goal;
  const Vec leg = goal - *leg_start_;
  const double length = norm(leg);
  if (!(length > kTinyM)) return goal;
  const Vec u{leg.x / length, leg.z / length};
  const double along =
      std::clamp(dot(position - *leg_start_, u), 0.0, length) + options_.lookahead_m;
  if (along >= length) return goal;
  return {leg_start_->x_m + along * u.x, leg_start_->z_m + along * u.z};
}

double Navigator::speed_for(double alpha_rad, const Waypoint& position) const {
  double v = std::min(plan_.speed_mps, limits_.max_speed_mps);
  if (std::abs(alpha_rad) > options_.behind_rad) return v * options_.turn_speed_fraction;
  v *= std::max(options_.turn_speed_fraction, std::cos(alpha_rad));
  if (on_final_leg()) {
    const double d = norm(plan_.waypoints[index_] - position);
    v *= std::clamp(d / options_.slow_radius_m, options_.min_speed_fraction, 1.0);
  }
  return v;
}

DriveCommand Navigator::update(const common::GroundPose& estimate,
                               std::span<const LandmarkEstimate> landmarks) {
  DriveCommand cmd;
  const Waypoint position = position_of(estimate);
  const bool usable =
      std::isfinite(estimate.x_m) && std::isfinite(estimate.z_m) && std::isfinite(estimate.phi_rad);
  if (usable) {
    if (!leg_start_) leg_start_ = position;
    if (plan_.mode == MotionMode::steps && !paused_ && !finished_ && last_position_) {
      travelled_since_pause_m_ += norm(position - *last_position_);
    }
    last_position_ = position;
    advance(position);
  }
  cmd.waypoint_index = index_;
  cmd.lap = lap_;
  cmd.target = plan_.waypoints[index_];
  cmd.finished = finished_;
  if (finished_ || !usable) return cmd;  // stand still: done, or no pose to steer on
  if (plan_.mode == MotionMode::steps && travelled_since_pause_m_ >= plan_.step_m) {
    paused_ = true;
  }
  if (paused_) {
    cmd.step_pause = true;
    return cmd;
  }
  if (const auto via = via_point(position, cmd.target, landmarks)) {
    // A rule shapes the path: steer straight at its via point.
    cmd.target = via->first;
    cmd.avoiding = via->second;
  } else {
    cmd.target = lookahead_point(position);
  }
  const double alpha = bearing_to(estimate, cmd.target);
  if (limits_.can_reverse) {
    if (std::abs(alpha) > options_.behind_rad) reversing_ = true;
    if (std::abs(alpha) < options_.reverse_until_rad) reversing_ = false;
  }
  if (reversing_) {
    // Backwards on the opposite lock: phi' = v tan(s) / L with v < 0 turns the heading towards
    // the target (alpha = pi turns left, as forwards).
    cmd.steer_rad = alpha >= 0.0 ? -limits_.max_steer_rad : limits_.max_steer_rad;
    cmd.speed_mps =
        -std::min(plan_.speed_mps, limits_.max_speed_mps) * options_.turn_speed_fraction;
    return cmd;
  }
  if (std::abs(alpha) > options_.behind_rad) {
    // Behind: full lock towards the nearer side (alpha = pi turns left).
    cmd.steer_rad = alpha >= 0.0 ? limits_.max_steer_rad : -limits_.max_steer_rad;
  } else {
    cmd.steer_rad = steer_towards(estimate, cmd.target, limits_);
  }
  cmd.speed_mps = speed_for(alpha, position);
  return cmd;
}

void Navigator::resume() {
  paused_ = false;
  travelled_since_pause_m_ = 0.0;
  last_position_.reset();
}

}  // namespace vergence::nav
