// The controller closed-loop against the DC-motor model: settling and overshoot, synchronised
// saccades, replanning continuity, velocity axes, quick stop, camera latch, encoder unwrap.
#include "vergence/fw/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rig.hpp"

namespace vergence::fw {
namespace {

using test::Rig;

TEST(Controller, StartsReadyWithHomingNone) {
  Rig r;
  r.start();
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const AxisStatus a = r.c.status().axes[i];
    EXPECT_EQ(a.state, DriveState::ready) << i;
    EXPECT_TRUE(a.homed);
    EXPECT_EQ(a.faults, 0u);
  }
  EXPECT_EQ(r.sim.last_out.gpio_out, 0u);
}

// Closed loop: a 0.5 rad move of the pan axis settles at the target within 1 mrad by 50 ms
// after the planned duration, never overshooting by more than 2 mrad (0.4 % of the move).
TEST(Controller, PositionMoveSettlesWithoutOvershoot) {
  Rig r;
  r.start();
  r.enable_all();
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::operating);
  double duration = 0.0;
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.5, 0.0, 0.0, &duration), CommandResult::ok);
  EXPECT_GT(duration, 0.1);
  double peak = -1.0, worst_following = 0.0;
  r.run(duration + 0.05, [&] {
    const AxisStatus a = r.axis(AxisId::pan);
    peak = std::max(peak, a.position_rad);
    worst_following = std::max(worst_following, std::fabs(a.reference_rad - a.position_rad));
  });
  const AxisStatus a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::operating);
  EXPECT_EQ(a.faults, 0u);
  EXPECT_NEAR(a.position_rad, 0.5, 1e-3);
  EXPECT_NEAR(a.reference_rad, 0.5, 1e-9);
  EXPECT_LE(peak, 0.5 + 2e-3);
  EXPECT_LE(worst_following, 0.01);  // well inside the 0.05 rad following-error limit
  EXPECT_NEAR(r.sim.motors[0].joint_rad(), 0.5, 1e-3);  // the plant agrees
}

TEST(Controller, ReversedDirectionAxisMovesTheRightWay) {
  Rig r;
  r.cfg.axes[1].direction = -1;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::elevation, -0.3), CommandResult::ok);
  r.run(0.5);
  EXPECT_NEAR(r.sim.motors[1].joint_rad(), -0.3, 1e-3);
  EXPECT_NEAR(r.axis(AxisId::elevation).position_rad, -0.3, 1e-3);
}

TEST(Controller, SaccadeAxesArriveTogetherAtThePlannedDuration) {
  Rig r;
  r.start();
  r.enable_all();
  const std::array<SaccadeTarget, 4> targets{{{AxisId::pan, 0.6},
                                              {AxisId::elevation, -0.2},
                                              {AxisId::vergence_left, 0.1},
                                              {AxisId::vergence_right, 0.15}}};
  double duration = 0.0;
  ASSERT_EQ(r.c.saccade(targets, &duration), CommandResult::ok);
  // The pure function predicts the same duration from the same start and limits.
  std::array<double, 4> start{}, target{};
  std::array<MotionLimits, 4> limits{};
  for (std::size_t k = 0; k < 4; ++k) {
    const AxisConfig& a = r.cfg.axes[axis_index(targets[k].axis)];
    target[k] = targets[k].target_rad;
    limits[k] = {a.max_velocity_rad_s, a.max_accel_rad_s2};
  }
  const auto predicted = saccade_duration_s(start, target, limits, r.cfg.servo_hz);
  ASSERT_TRUE(predicted.ok());
  EXPECT_NEAR(duration, *predicted.value, 1e-9);
  // Reference arrival: every axis' reference reaches its target on the same tick.
  std::array<int, 4> arrival{-1, -1, -1, -1};
  int tick = 0;
  r.run(duration + 0.1, [&] {
    ++tick;
    for (std::size_t k = 0; k < 4; ++k) {
      const AxisStatus a = r.axis(targets[k].axis);
      if (arrival[k] < 0 && std::fabs(a.reference_rad - targets[k].target_rad) < 1e-9 &&
          a.reference_velocity_rad_s == 0.0) {
        arrival[k] = tick;
      }
    }
  });
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_GE(arrival[k], 0) << k;
    EXPECT_EQ(arrival[k], arrival[0]) << k;
    EXPECT_NEAR(r.axis(targets[k].axis).position_rad, targets[k].target_rad, 1e-3) << k;
  }
  // Start latency (plan_latency_ticks) plus the planned ticks.
  EXPECT_EQ(arrival[0], static_cast<int>(std::lround(duration * r.cfg.servo_hz)) +
                            static_cast<int>(r.cfg.plan_latency_ticks) - 1 + 1);
}

// The tick (counted from now) at which each of the five position axes' references starts to
// play a profile, over the next 10 ms (-1: none started).
std::array<int, 5> profile_start_ticks(Rig& r) {
  std::array<int, 5> started{-1, -1, -1, -1, -1};
  int tick = 0;
  r.run(0.01, [&] {
    ++tick;
    for (std::size_t i = 0; i < started.size(); ++i) {
      if (started[i] < 0 &&
          r.c.axis(static_cast<AxisId>(i)).reference().mode() == TrajectoryRunner::Mode::profile) {
        started[i] = tick;
      }
    }
  });
  return started;
}

// At most four profiles start in one servo tick (each start costs the tick ~50 instructions):
// a move posted in the same main-loop pass as a four-axis saccade starts one tick after it,
// and a four-axis saccade posted after a move one tick after the move. Each still plays its
// plan from its own start and arrives.
TEST(Controller, NoMoreThanFourProfilesStartInOneTick) {
  const std::array<SaccadeTarget, 4> head{{{AxisId::pan, 0.3},
                                           {AxisId::elevation, -0.2},
                                           {AxisId::vergence_left, 0.1},
                                           {AxisId::vergence_right, 0.15}}};
  const std::size_t pan = axis_index(AxisId::pan), steering = axis_index(AxisId::steering);
  {
    Rig r;
    r.start();
    r.enable_all();
    ASSERT_EQ(r.c.saccade(head, nullptr), CommandResult::ok);
    ASSERT_EQ(r.c.move_to(AxisId::steering, 0.2), CommandResult::ok);
    const auto started = profile_start_ticks(r);
    ASSERT_GT(started[pan], 0);
    for (const SaccadeTarget& t : head)
      EXPECT_EQ(started[axis_index(t.axis)], started[pan]) << "the saccade's axes start together";
    EXPECT_EQ(started[steering], started[pan] + 1);
  }
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::steering, -0.2), CommandResult::ok);
  ASSERT_EQ(r.c.saccade(head, nullptr), CommandResult::ok);
  const auto started = profile_start_ticks(r);
  ASSERT_GT(started[steering], 0);
  EXPECT_EQ(started[pan], started[steering] + 1);
  r.run(1.0);
  EXPECT_NEAR(r.axis(AxisId::pan).position_rad, 0.3, 1e-3);
  EXPECT_NEAR(r.axis(AxisId::steering).position_rad, -0.2, 1e-3);
}

// A saccade replanned mid-move (new targets while every axis moves fast): the references
// still reach their targets on one tick, at the replan's start plus its planned duration,
// with no velocity jump at the replan.
TEST(Controller, ReplannedSaccadeArrivesTogether) {
  Rig r;
  r.start();
  r.enable_all();
  const std::array<SaccadeTarget, 4> first{{{AxisId::pan, 0.6},
                                            {AxisId::elevation, -0.3},
                                            {AxisId::vergence_left, 0.4},
                                            {AxisId::vergence_right, 0.05}}};
  const std::array<SaccadeTarget, 4> second{{{AxisId::pan, 0.2},
                                             {AxisId::elevation, -0.25},
                                             {AxisId::vergence_left, 0.45},
                                             {AxisId::vergence_right, 0.3}}};
  ASSERT_EQ(r.c.saccade(first), CommandResult::ok);
  double duration = 0.0;
  int tick = 0, replan_tick = -1;
  std::array<int, 4> arrival{-1, -1, -1, -1};
  std::array<double, 4> prev_v{}, worst_dv{};
  r.run(0.6, [&] {
    ++tick;
    if (tick == 600) {
      ASSERT_EQ(r.c.saccade(second, &duration), CommandResult::ok);
      replan_tick = tick;
    }
    for (std::size_t k = 0; k < 4; ++k) {
      const AxisStatus a = r.axis(second[k].axis);
      worst_dv[k] = std::max(worst_dv[k], std::fabs(a.reference_velocity_rad_s - prev_v[k]));
      prev_v[k] = a.reference_velocity_rad_s;
      if (replan_tick > 0 && arrival[k] < 0 &&
          std::fabs(a.reference_rad - second[k].target_rad) < 1e-9 &&
          a.reference_velocity_rad_s == 0.0) {
        arrival[k] = tick;
      }
    }
  });
  ASSERT_GT(duration, 0.0);
  for (std::size_t k = 0; k < 4; ++k) {
    const AxisConfig& a = r.cfg.axes[axis_index(second[k].axis)];
    EXPECT_LE(worst_dv[k], a.max_accel_rad_s2 / r.cfg.servo_hz * 1.0001) << k;
    EXPECT_EQ(arrival[k], arrival[0]) << k;
  }
  EXPECT_EQ(arrival[0], replan_tick + static_cast<int>(r.cfg.plan_latency_ticks) +
                            static_cast<int>(std::lround(duration * r.cfg.servo_hz)));
}

// FaultClear's selection: one fault (by bit) on one axis, the others stay; a fault whose cause
// persists (e-stop pressed) stays latched whatever the request, and persisting_faults says so.
TEST(Controller, ClearFaultsSelectsFaultsAndAxes) {
  Rig r;
  r.start(fault::parameter_store_corrupt);
  r.sim.gpio_in = gpio_in::emergency_stop;
  r.run(0.001);
  constexpr std::uint32_t both = fault::parameter_store_corrupt | fault::emergency_stop;
  EXPECT_EQ(r.axis(AxisId::pan).faults, both);
  EXPECT_EQ(r.c.persisting_faults(AxisId::pan), fault::emergency_stop);
  EXPECT_EQ(r.c.persisting_faults(AxisId::pan, fault::parameter_store_corrupt), 0u);
  // Still pressed: asking for the e-stop fault clears nothing.
  EXPECT_EQ(r.c.clear_faults(AxisId::pan, fault::emergency_stop), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).faults, both);
  // One fault on one axis: pan loses the store fault only; elevation keeps both.
  EXPECT_EQ(r.c.clear_faults(AxisId::pan, fault::parameter_store_corrupt), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).faults, fault::emergency_stop);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::fault);
  EXPECT_EQ(r.axis(AxisId::elevation).faults, both);
  // Released: the e-stop fault of every axis, nothing else.
  r.sim.gpio_in = 0;
  r.run(0.001);
  EXPECT_EQ(r.c.persisting_faults(AxisId::pan), 0u);
  EXPECT_EQ(r.c.request_all(AxisRequest::clear_faults, fault::emergency_stop), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).faults, 0u);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  EXPECT_EQ(r.axis(AxisId::elevation).faults, fault::parameter_store_corrupt);
  EXPECT_EQ(r.axis(AxisId::elevation).state, DriveState::fault);
  // A fault that is not latched: nothing to do.
  EXPECT_EQ(r.c.clear_faults(AxisId::elevation, fault::following_error), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::elevation).faults, fault::parameter_store_corrupt);
  // All of them.
  EXPECT_EQ(r.c.request_all(AxisRequest::clear_faults), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.c.status().faults, 0u);
}

TEST(Controller, ReplanningMidMoveHasNoVelocityJump) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::pan, 1.0), CommandResult::ok);
  const double a_max = r.cfg.axes[0].max_accel_rad_s2;
  const double dv_bound = a_max / r.cfg.servo_hz * 1.0001;
  double prev_v = 0.0, prev_p = 0.0, worst_dv = 0.0, worst_dp = 0.0;
  bool first = true;
  int k = 0;
  r.run(1.2, [&] {
    ++k;
    // New targets while moving: back, ahead, back again.
    if (k == 1000) {
      EXPECT_EQ(r.c.move_to(AxisId::pan, -0.4), CommandResult::ok);
    }
    if (k == 2500) {
      EXPECT_EQ(r.c.move_to(AxisId::pan, 0.8), CommandResult::ok);
    }
    if (k == 2600) {
      EXPECT_EQ(r.c.move_to(AxisId::pan, 0.2), CommandResult::ok);
    }
    const AxisStatus a = r.axis(AxisId::pan);
    if (!first) {
      worst_dv = std::max(worst_dv, std::fabs(a.reference_velocity_rad_s - prev_v));
      worst_dp = std::max(worst_dp, std::fabs(a.reference_rad - prev_p));
    }
    first = false;
    prev_v = a.reference_velocity_rad_s;
    prev_p = a.reference_rad;
  });
  EXPECT_LE(worst_dv, dv_bound);
  EXPECT_LE(worst_dp, r.cfg.axes[0].max_velocity_rad_s / r.cfg.servo_hz * 1.0001);
  r.run(1.0);
  EXPECT_NEAR(r.axis(AxisId::pan).position_rad, 0.2, 1e-3);
  EXPECT_EQ(r.axis(AxisId::pan).faults, 0u);
}

TEST(Controller, RefusesMotionWithReasons) {
  Rig r;
  r.start();
  EXPECT_EQ(r.c.move_to(AxisId::pan, 0.1), CommandResult::not_operating);
  r.enable_all();
  EXPECT_EQ(r.c.move_to(AxisId::pan, 10.0), CommandResult::out_of_limits);
  EXPECT_EQ(r.c.move_to(AxisId::pan, std::numeric_limits<double>::quiet_NaN()),
            CommandResult::invalid_argument);
  EXPECT_EQ(r.c.move_to(AxisId::drive, 0.1), CommandResult::wrong_axis_kind);
  EXPECT_EQ(r.c.move_to(static_cast<AxisId>(9), 0.1), CommandResult::invalid_axis);
  EXPECT_EQ(r.c.set_velocity(AxisId::drive, 1000.0), CommandResult::out_of_limits);
  const std::array<SaccadeTarget, 2> twice{{{AxisId::pan, 0.1}, {AxisId::pan, 0.2}}};
  EXPECT_EQ(r.c.saccade(twice), CommandResult::invalid_argument);
  EXPECT_STREQ(to_string(CommandResult::not_homed), "axis not homed: home it first");
}

TEST(Controller, NotFittedAxisStaysDisabled) {
  Rig r;
  r.cfg.axes[3].fitted = false;
  r.start();
  EXPECT_EQ(r.c.enable(AxisId::vergence_right), CommandResult::not_fitted);
  r.enable_all();
  EXPECT_EQ(r.axis(AxisId::vergence_right).state, DriveState::disabled);
  EXPECT_EQ(r.sim.last_out.gpio_out & gpio_out::axis_enable(3), 0u);
  EXPECT_EQ(r.sim.last_out.pwm_duty[3], 0);
}

TEST(Controller, DriveVelocityRampIsAccelerationLimited) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.set_velocity(AxisId::drive, 10.0), CommandResult::ok);
  const double a_max = r.cfg.axes[5].max_accel_rad_s2;
  double prev = 0.0, worst = 0.0;
  r.run(1.0, [&] {
    const double v = r.axis(AxisId::drive).reference_velocity_rad_s;
    worst = std::max(worst, std::fabs(v - prev));
    prev = v;
  });
  EXPECT_LE(worst, a_max / r.cfg.servo_hz * 1.0001);
  EXPECT_NEAR(r.axis(AxisId::drive).reference_velocity_rad_s, 10.0, 1e-9);
  EXPECT_NEAR(r.axis(AxisId::drive).velocity_rad_s, 10.0, 0.05);
  // The odometry integrates the wheel: 0.1 m radius, straight ahead.
  const OdometryPose pose = r.c.status().pose;
  EXPECT_GT(pose.z_m, 0.1);
  EXPECT_NEAR(pose.x_m, 0.0, 1e-6);
  EXPECT_NEAR(pose.z_m, pose.distance_m, 1e-9);
}

// The tick queues the odometry's samples and the main loop integrates them: the controller's
// odometry is exactly an Odometry stepped every tick with the same counts. A main loop that
// stalls longer than the queue loses no wheel count and says so.
TEST(Controller, OdometryFromTheQueueEqualsPerTickStepping) {
  Rig r;
  r.start();
  r.enable_all();
  Odometry direct;
  direct.configure(r.cfg.odometry, r.cfg.axes[axis_index(AxisId::drive)],
                   r.cfg.axes[axis_index(AxisId::steering)]);
  direct.reset();
  // enable_all() ran ticks already: start from the controller's state (the base was still).
  ASSERT_EQ(r.c.status().odometry.wheel_counts, 0);
  const auto feed = [&] {
    direct.step(r.c.axis(AxisId::drive).delta_counts(),
                r.c.axis(AxisId::steering).position_counts());
  };
  ASSERT_EQ(r.c.set_velocity(AxisId::drive, 10.0), CommandResult::ok);
  ASSERT_EQ(r.c.move_to(AxisId::steering, 0.4), CommandResult::ok);
  r.run(1.0, feed);
  ASSERT_EQ(r.c.move_to(AxisId::steering, -0.3), CommandResult::ok);
  r.run(1.0, feed);
  const ControllerStatus s = r.c.status();
  EXPECT_GT(s.pose.distance_m, 0.5);
  EXPECT_GT(std::fabs(s.pose.heading_rad), 0.1);
  EXPECT_EQ(s.odometry.wheel_counts, direct.state().wheel_counts);
  EXPECT_EQ(s.odometry.heading, direct.state().heading);
  EXPECT_EQ(s.odometry.x_q31, direct.state().x_q31);
  EXPECT_EQ(s.odometry.z_q31, direct.state().z_q31);
  EXPECT_EQ(s.odometry_overflows, 0u);

  // A main loop stalled for 200 ticks: the queue holds 64, the tick carries the rest.
  for (int k = 0; k < 200; ++k) {
    r.c.tick();
    r.sim.advance_plant();
    feed();
  }
  const ControllerStatus stalled = r.c.status();
  EXPECT_GT(stalled.odometry_overflows, 0u);
  r.run(0.01, feed);  // the carry is queued as soon as there is room
  EXPECT_EQ(r.c.status().odometry.wheel_counts, direct.state().wheel_counts);
}

TEST(Controller, PositionAxisJogStopsAtTheSoftLimit) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.set_velocity(AxisId::steering, 1.0), CommandResult::ok);
  r.run(2.0);
  EXPECT_NEAR(r.axis(AxisId::steering).position_rad, r.cfg.axes[4].soft_max_rad, 2e-3);
  ASSERT_EQ(r.c.set_velocity(AxisId::steering, -1.0), CommandResult::ok);
  r.run(0.3);
  ASSERT_EQ(r.c.set_velocity(AxisId::steering, 0.0), CommandResult::ok);
  r.run(0.5);
  const double held = r.axis(AxisId::steering).reference_rad;
  r.run(0.2);
  EXPECT_EQ(r.axis(AxisId::steering).reference_rad, held);
  EXPECT_GT(held, r.cfg.axes[4].soft_min_rad);
}

TEST(Controller, QuickStopDeceleratesThenHoldsAndResumes) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::pan, 2.5), CommandResult::ok);
  r.run(0.2);
  const double v0 = r.axis(AxisId::pan).reference_velocity_rad_s;
  ASSERT_GT(v0, 5.0);
  ASSERT_EQ(r.c.quick_stop(AxisId::pan), CommandResult::ok);
  const double decel = r.cfg.axes[0].quick_stop_decel_rad_s2;
  r.run(v0 / decel + 0.01);
  AxisStatus a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::quick_stop);
  EXPECT_EQ(a.reference_velocity_rad_s, 0.0);
  EXPECT_NE(r.sim.last_out.gpio_out & gpio_out::axis_enable(0), 0u);  // holding
  EXPECT_EQ(r.c.move_to(AxisId::pan, 0.0), CommandResult::not_operating);
  ASSERT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.0), CommandResult::ok);
  r.run(1.0);
  EXPECT_NEAR(r.axis(AxisId::pan).position_rad, 0.0, 1e-3);
}

TEST(Controller, CameraTriggerLatchesEveryAxisAtTheEdge) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::pan, 1.0), CommandResult::ok);
  CaptureEvent ev;
  EXPECT_FALSE(r.c.take_capture(ev));
  r.run(0.2);
  // An edge 30 µs before the next tick's sample.
  const double pan_before = r.sim.motors[0].joint_rad();
  r.sim.trigger_time_us = r.sim.now_us() - 30;
  r.sim.trigger_edges = 1;
  r.run(0.0001);
  ASSERT_TRUE(r.c.take_capture(ev));
  EXPECT_EQ(ev.frame_counter, 1u);
  EXPECT_EQ(ev.missed, 0u);
  EXPECT_EQ(ev.trigger_time_us, r.sim.trigger_time_us);
  EXPECT_NEAR(ev.position_rad[0], pan_before, 2e-4);
  EXPECT_FALSE(r.c.take_capture(ev));  // delivered once
  // Three edges before the main loop looks: one capture, two missed.
  r.sim.trigger_edges = 2;
  r.run(0.0001);
  r.sim.trigger_edges = 4;
  r.run(0.0001);
  ASSERT_TRUE(r.c.take_capture(ev));
  EXPECT_EQ(ev.frame_counter, 4u);
  EXPECT_EQ(ev.missed, 2u);
}

TEST(Controller, EncoderUnwrapsAcrossManyCounterWraps) {
  Rig r;
  r.start();
  r.enable_all();
  // 2.5 rad on the pan axis is 2.5·8192·20/2π ≈ 65 000 counts: the 16-bit counter wraps.
  ASSERT_EQ(r.c.move_to(AxisId::pan, 2.5), CommandResult::ok);
  r.run(1.0);
  ASSERT_EQ(r.c.move_to(AxisId::pan, -2.5), CommandResult::ok);
  r.run(1.5);
  EXPECT_NEAR(r.axis(AxisId::pan).position_rad, -2.5, 1e-3);
  EXPECT_NEAR(r.sim.motors[0].joint_rad(), -2.5, 1e-3);
  // The drive wheel at 20 rad/s for 3 s wraps the counter about 50 times.
  ASSERT_EQ(r.c.set_velocity(AxisId::drive, 20.0), CommandResult::ok);
  r.run(3.0);
  const double wheel_counts = static_cast<double>(r.axis(AxisId::drive).position_counts);
  // The plant has run one period (2 mrad at 20 rad/s) past the last sample.
  EXPECT_NEAR(wheel_counts / r.cfg.axes[5].counts_per_rad(),
              r.sim.motors[5].joint_rad() - 20.0 / r.cfg.servo_hz, 1e-3);
  EXPECT_GT(wheel_counts, 10 * 65536.0);
}

}  // namespace
}  // namespace vergence::fw
