// The navigator: the frame conventions, the steering law, and closed-loop runs on a bicycle
// integrated here (round trips, obstacle rules passed on the required side, steps).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "vergence/nav/navigator.hpp"

namespace vergence::nav {
namespace {

constexpr double kDt = 0.02;  // control step, s

// The bicycle of navigator.hpp, integrated with the midpoint rule.
common::GroundPose drive(const common::GroundPose& p, const DriveCommand& cmd,
                         const VehicleLimits& limits, double dt) {
  const double phi_rate = cmd.speed_mps * std::tan(cmd.steer_rad) / limits.wheelbase_m;
  const double phi_mid = p.phi_rad + 0.5 * phi_rate * dt;
  return {p.x_m + cmd.speed_mps * std::sin(phi_mid) * dt,
          p.z_m + cmd.speed_mps * std::cos(phi_mid) * dt, p.phi_rad + phi_rate * dt};
}

double distance(const common::GroundPose& p, const Waypoint& w) {
  return std::hypot(p.x_m - w.x_m, p.z_m - w.z_m);
}

TEST(Frames, LeftIsPlusXAtZeroHeading) {
  // Forward (sin phi, cos phi), left (cos phi, -sin phi): at phi = 0 the left is +x.
  EXPECT_NEAR(bearing_to({0.0, 0.0, 0.0}, {1.0, 0.0}), std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(bearing_to({0.0, 0.0, 0.0}, {-1.0, 0.0}), -std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(bearing_to({0.0, 0.0, 0.0}, {0.0, 1.0}), 0.0, 1e-12);
  // Facing +x (phi = 90 deg), the left is -z.
  EXPECT_NEAR(bearing_to({0.0, 0.0, std::numbers::pi / 2.0}, {0.0, -1.0}), std::numbers::pi / 2.0,
              1e-12);
  // Positive steering turns towards +phi, i.e. the robot drifts to +x (its left) from phi = 0.
  const VehicleLimits limits;
  DriveCommand cmd;
  cmd.steer_rad = 0.3;
  cmd.speed_mps = 0.5;
  common::GroundPose p;
  for (int i = 0; i < 50; ++i)
    p = drive(p, cmd, limits, kDt);
  EXPECT_GT(p.phi_rad, 0.0);
  EXPECT_GT(p.x_m, 0.0);
}

TEST(SteerTowards, SignFormulaAndClamp) {
  const VehicleLimits limits;  // L = 0.5, max 0.5 rad
  const common::GroundPose origin;
  EXPECT_GT(steer_towards(origin, {0.5, 5.0}, limits), 0.0);  // target on the left
  EXPECT_LT(steer_towards(origin, {-0.5, 5.0}, limits), 0.0);
  EXPECT_DOUBLE_EQ(steer_towards(origin, {0.0, 5.0}, limits), 0.0);
  // s = atan(2 L sin(alpha) / d).
  const Waypoint t{0.3, 4.0};
  const double alpha = std::atan2(0.3, 4.0);
  EXPECT_NEAR(steer_towards(origin, t, limits),
              std::atan(2.0 * 0.5 * std::sin(alpha) / std::hypot(0.3, 4.0)), 1e-12);
  // A target close and far to the side wants more than full lock.
  EXPECT_DOUBLE_EQ(steer_towards(origin, {1.0, 0.1}, limits), 0.5);
  EXPECT_DOUBLE_EQ(steer_towards(origin, {-1.0, 0.1}, limits), -0.5);
  EXPECT_DOUBLE_EQ(steer_towards(origin, {0.0, 0.0}, limits), 0.0);
  // The same geometry rotated: facing -z, a target at -x is on the left.
  EXPECT_GT(steer_towards({0.0, 0.0, std::numbers::pi}, {-0.5, -5.0}, limits), 0.0);
}

Plan straight_plan(std::vector<Waypoint> waypoints) {
  Plan plan;
  plan.name = "test";
  plan.waypoints = std::move(waypoints);
  return plan;
}

TEST(Navigator, RefusesUnusablePlansAndLimits) {
  EXPECT_THROW(Navigator(Plan{}, VehicleLimits{}), NavError);
  Plan bad = straight_plan({{0.0, 1.0}});
  bad.speed_mps = std::nan("");
  EXPECT_THROW(Navigator(bad, VehicleLimits{}), NavError);
  EXPECT_THROW(Navigator(straight_plan({{0.0, 1.0}}), VehicleLimits{0.0, 0.5, 0.5}), NavError);
  EXPECT_THROW(Navigator(straight_plan({{0.0, 1.0}}), VehicleLimits{0.5, 2.0, 0.5}), NavError);
  EXPECT_THROW(Navigator(straight_plan({{0.0, 1.0}}), VehicleLimits{0.5, 0.5, -1.0}), NavError);
}

TEST(Navigator, TargetBehindTurnsOnFullLockSlowly) {
  Navigator nav(straight_plan({{0.0, -3.0}}), VehicleLimits{});
  const DriveCommand cmd = nav.update({0.0, 0.0, 0.0}, {});
  EXPECT_DOUBLE_EQ(std::abs(cmd.steer_rad), 0.5);
  EXPECT_LT(cmd.speed_mps, 0.3 * 0.5);
  EXPECT_GT(cmd.speed_mps, 0.0);
  // Slightly to the right behind: turn right.
  Navigator right(straight_plan({{-0.5, -3.0}}), VehicleLimits{});
  EXPECT_DOUBLE_EQ(right.update({0.0, 0.0, 0.0}, {}).steer_rad, -0.5);
}

TEST(Navigator, ViaPointOnTheRequiredSide) {
  Plan plan = straight_plan({{0.0, 10.0}});
  plan.rules = {{"a", Side::left, 0.6}};
  const std::vector<LandmarkEstimate> ahead{{"a", 0.0, 5.0}};
  Navigator left(plan, VehicleLimits{});
  DriveCommand cmd = left.update({0.0, 0.0, 0.0}, ahead);
  EXPECT_EQ(cmd.avoiding, "a");
  // Keep left of A, travelling +z: the via point is at +x of A (the robot's left).
  EXPECT_NEAR(cmd.target.x_m, 0.6, 1e-12);
  EXPECT_NEAR(cmd.target.z_m, 5.0, 1e-12);
  EXPECT_GT(cmd.steer_rad, 0.0);

  plan.rules[0].side = Side::right;
  Navigator right(plan, VehicleLimits{});
  cmd = right.update({0.0, 0.0, 0.0}, ahead);
  EXPECT_NEAR(cmd.target.x_m, -0.6, 1e-12);
  EXPECT_LT(cmd.steer_rad, 0.0);

  // Already clear on the required side, behind, beyond the target, unknown or far off: ignored.
  for (const LandmarkEstimate& l : std::vector<LandmarkEstimate>{{"a", 1.0, 5.0},
                                                                 {"a", 0.0, -1.0},
                                                                 {"a", 0.0, 12.0},
                                                                 {"b", 0.0, 5.0},
                                                                 {"a", -3.0, 5.0}}) {
    Navigator nav(plan, VehicleLimits{});
    const std::vector<LandmarkEstimate> one{l};
    cmd = nav.update({0.0, 0.0, 0.0}, one);
    EXPECT_TRUE(cmd.avoiding.empty()) << l.label << " " << l.x_m << " " << l.z_m;
    EXPECT_DOUBLE_EQ(cmd.target.x_m, 0.0);
  }
}

struct Leg {
  std::size_t index = 0;
  int lap = 0;
  double min_distance_m = 1e9;
};

struct RoundTrip {
  std::vector<Leg> legs;
  common::GroundPose end;
  double max_abs_x_m = 0.0;
  double min_speed_mps = 0.0;
  bool finished = false;
};

// Drives the round trip 0 -> (0, 6) -> (0, 0) twice on the bicycle, steering on the true pose.
RoundTrip drive_round_trip(const Plan& plan, const VehicleLimits& limits) {
  Navigator nav(plan, limits);
  RoundTrip run;
  common::GroundPose truth;
  for (double t = 0.0; t < 300.0 && !nav.finished(); t += kDt) {
    const DriveCommand cmd = nav.update(truth, {});
    if (cmd.finished) break;
    if (run.legs.empty() || run.legs.back().index != cmd.waypoint_index ||
        run.legs.back().lap != cmd.lap) {
      run.legs.push_back({cmd.waypoint_index, cmd.lap, 1e9});
    }
    EXPECT_LE(std::abs(cmd.speed_mps), plan.speed_mps + 1e-12);
    EXPECT_LE(std::abs(cmd.steer_rad), limits.max_steer_rad + 1e-12);
    run.min_speed_mps = std::min(run.min_speed_mps, cmd.speed_mps);
    truth = drive(truth, cmd, limits, kDt);
    run.max_abs_x_m = std::max(run.max_abs_x_m, std::abs(truth.x_m));
    Leg& leg = run.legs.back();
    leg.min_distance_m = std::min(leg.min_distance_m, distance(truth, plan.waypoints[leg.index]));
  }
  run.end = truth;
  run.finished = nav.finished();
  const DriveCommand last = nav.update(truth, {});
  EXPECT_TRUE(last.finished);
  EXPECT_DOUBLE_EQ(last.speed_mps, 0.0);
  return run;
}

void expect_every_waypoint_reached(const Plan& plan, const RoundTrip& run) {
  ASSERT_TRUE(run.finished);
  ASSERT_EQ(run.legs.size(), 4U);
  for (std::size_t i = 0; i < run.legs.size(); ++i) {
    EXPECT_EQ(run.legs[i].index, i % 2);
    EXPECT_EQ(run.legs[i].lap, static_cast<int>(i / 2));
    EXPECT_LE(run.legs[i].min_distance_m, plan.arrive_tolerance_m) << "leg " << i;
  }
  EXPECT_LE(distance(run.end, {0.0, 0.0}), plan.arrive_tolerance_m);
}

TEST(Navigator, ClosedLoopRoundTripTwoLaps) {
  Plan plan = straight_plan({{0.0, 6.0}, {0.0, 0.0}});
  plan.laps = 2;
  const RoundTrip run = drive_round_trip(plan, VehicleLimits{});
  expect_every_waypoint_reached(plan, run);
  EXPECT_GE(run.min_speed_mps, 0.0);  // forwards only
  // A forward U-turn on full lock sweeps 2R = 2 L / tan(max_steer) to the side.
  EXPECT_GT(run.max_abs_x_m, 1.5);
}

TEST(Navigator, ClosedLoopRoundTripReversingStaysInTheCorridor) {
  Plan plan = straight_plan({{0.0, 6.0}, {0.0, 0.0}});
  plan.laps = 2;
  VehicleLimits limits;
  limits.can_reverse = true;
  const RoundTrip run = drive_round_trip(plan, limits);
  expect_every_waypoint_reached(plan, run);
  EXPECT_LT(run.min_speed_mps, 0.0);  // three-point turns
  EXPECT_LT(run.max_abs_x_m, 0.9);    // inside the 2 m corridor of config/worlds/corridor.yaml
}

TEST(Navigator, NearMissCountsAsPassed) {
  // Waypoints missed by more than the tolerance but passed along their legs are not circled back
  // to: the next one becomes the target.
  Navigator nav(straight_plan({{0.0, 2.0}, {0.5, 4.0}, {0.5, 8.0}}), VehicleLimits{});
  const common::GroundPose beside{0.5, 4.3, 0.0};
  static_cast<void>(nav.update({0.5, 0.0, 0.0}, {}));  // leg 0 starts here
  static_cast<void>(nav.update({0.3, 2.5, 0.0}, {}));  // beyond (0, 2) along the leg: passed
  const DriveCommand cmd = nav.update(beside, {});
  EXPECT_EQ(cmd.waypoint_index, 2U);
}

TEST(Navigator, WaypointsAllAtTheStartFinishAtOnceWhateverTheLaps) {
  Plan plan = straight_plan(std::vector<Waypoint>(1000, Waypoint{0.0, 0.0}));
  plan.laps = 100000;  // 1e8 reaches if walked one by one
  Navigator nav(plan, VehicleLimits{});
  const DriveCommand cmd = nav.update({0.05, 0.0, 0.0}, {});
  EXPECT_TRUE(cmd.finished);
  EXPECT_EQ(cmd.lap, plan.laps - 1);
  EXPECT_EQ(cmd.waypoint_index, 999U);
  EXPECT_DOUBLE_EQ(cmd.speed_mps, 0.0);
}

// Side of landmark `l` seen from pose `p`: +1 on the robot's left, -1 on its right.
double side_of(const common::GroundPose& p, const LandmarkEstimate& l) {
  const double ox = l.x_m - p.x_m;
  const double oz = l.z_m - p.z_m;
  // Offset dotted with the robot's left (cos phi, -sin phi).
  return std::copysign(1.0, ox * std::cos(p.phi_rad) - oz * std::sin(p.phi_rad));
}

TEST(Navigator, ObstacleCoursePassesEachLandmarkOnTheRequiredSide) {
  // config/plans/obstacle-course.yaml with the benches of config/worlds/corridor.yaml: keep
  // right of bench_1, left of bench_2, then on to (0, 16.5).
  const Plan plan = load_plan(VERGENCE_SOURCE_DIR "/config/plans/obstacle-course.yaml");
  ASSERT_EQ(plan.rules.size(), 2U);
  const std::vector<LandmarkEstimate> landmarks{
      {"bench_1", 0.7, 7.5}, {"bench_2", -0.7, 14.0}, {"target_a", 0.98, 4.0}};
  const VehicleLimits limits;
  Navigator nav(plan, limits);
  common::GroundPose truth;
  double closest[2] = {1e9, 1e9};
  double side_at_closest[2] = {0.0, 0.0};
  double max_abs_x = 0.0;
  bool avoided[2] = {false, false};
  for (double t = 0.0; t < 200.0 && !nav.finished(); t += kDt) {
    const DriveCommand cmd = nav.update(truth, landmarks);
    if (cmd.avoiding == "bench_1") avoided[0] = true;
    if (cmd.avoiding == "bench_2") avoided[1] = true;
    truth = drive(truth, cmd, limits, kDt);
    max_abs_x = std::max(max_abs_x, std::abs(truth.x_m));
    for (int i = 0; i < 2; ++i) {
      const double d = distance(truth, {landmarks[static_cast<std::size_t>(i)].x_m,
                                        landmarks[static_cast<std::size_t>(i)].z_m});
      if (d < closest[i]) {
        closest[i] = d;
        side_at_closest[i] = side_of(truth, landmarks[static_cast<std::size_t>(i)]);
      }
    }
  }
  ASSERT_TRUE(nav.finished());
  EXPECT_TRUE(avoided[0]);
  EXPECT_TRUE(avoided[1]);
  // Keep right of bench_1: bench_1 on the robot's left. Keep left of bench_2: on its right.
  EXPECT_EQ(side_at_closest[0], 1.0);
  EXPECT_EQ(side_at_closest[1], -1.0);
  EXPECT_GE(closest[0], 0.3);
  EXPECT_GE(closest[1], 0.3);
  EXPECT_LT(max_abs_x, 0.8);  // inside the 2 m corridor with room for the robot's width
  EXPECT_LE(distance(truth, {0.0, 16.5}), plan.arrive_tolerance_m);
}

TEST(Navigator, StepsPauseAfterEachStepAndResume) {
  Plan plan = straight_plan({{0.0, 5.0}});
  plan.mode = MotionMode::steps;
  plan.step_m = 1.0;
  const VehicleLimits limits;
  Navigator nav(plan, limits);
  common::GroundPose truth;
  std::vector<double> pause_z;
  for (double t = 0.0; t < 100.0 && !nav.finished(); t += kDt) {
    DriveCommand cmd = nav.update(truth, {});
    if (cmd.step_pause) {
      EXPECT_DOUBLE_EQ(cmd.speed_mps, 0.0);
      EXPECT_TRUE(nav.paused());
      pause_z.push_back(truth.z_m);
      // Still paused until resume(), whatever the estimate does meanwhile.
      cmd = nav.update({truth.x_m + 0.05, truth.z_m, truth.phi_rad}, {});
      EXPECT_TRUE(cmd.step_pause);
      EXPECT_DOUBLE_EQ(cmd.speed_mps, 0.0);
      nav.resume();
      continue;
    }
    truth = drive(truth, cmd, limits, kDt);
  }
  ASSERT_TRUE(nav.finished());
  ASSERT_EQ(pause_z.size(), 4U);
  for (std::size_t i = 0; i < pause_z.size(); ++i) {
    EXPECT_NEAR(pause_z[i], static_cast<double>(i + 1), 0.02) << "pause " << i;
  }
}

}  // namespace
}  // namespace vergence::nav
