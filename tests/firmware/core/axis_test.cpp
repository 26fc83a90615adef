// Each fault's reaction and recovery rule, the drive state machine's transitions, homing.
#include "vergence/fw/axis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rig.hpp"

namespace vergence::fw {
namespace {

using test::Rig;

bool bridge(const Rig& r, std::size_t i) {
  return (r.sim.last_out.gpio_out & gpio_out::axis_enable(i)) != 0;
}

TEST(AxisFaults, HeartbeatLossStopsAtMaxDecelThenDisablesAndLatches) {
  Rig r;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::pan, 2.5, 3.0), CommandResult::ok);  // 0.85 s at 3 rad/s
  ASSERT_EQ(r.c.set_velocity(AxisId::drive, 15.0), CommandResult::ok);
  r.run(0.3);
  const double v0 = r.axis(AxisId::pan).reference_velocity_rad_s;
  ASSERT_NEAR(v0, 3.0, 1e-3);  // tick quantisation lowers the cruise a little
  r.send_heartbeats = false;
  // The last heartbeat was at most 10 ms ago; nothing happens before 100 ms of silence.
  r.run(0.085);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::operating);
  // It trips within the next 15 ms (100 ms after the last heartbeat), tick by tick.
  int ticks = 0;
  while (r.axis(AxisId::pan).faults == 0 && ticks < 150) {
    r.run(1.0 / r.cfg.servo_hz);
    ++ticks;
  }
  AxisStatus a = r.axis(AxisId::pan);
  EXPECT_LT(ticks, 150);
  EXPECT_EQ(a.state, DriveState::fault_reaction);
  EXPECT_NE(a.faults & fault::heartbeat_lost, 0u);
  EXPECT_NE(r.axis(AxisId::drive).faults & fault::heartbeat_lost, 0u);
  EXPECT_TRUE(bridge(r, 0));  // braking, under control
  // Decelerating at the quick-stop deceleration, tick by tick.
  const double decel = r.cfg.axes[0].quick_stop_decel_rad_s2;
  double prev = a.reference_velocity_rad_s, worst = 0.0;
  r.run(v0 / decel + 0.02, [&] {
    const double v = r.axis(AxisId::pan).reference_velocity_rad_s;
    worst = std::max(worst, std::fabs(v - prev));
    prev = v;
  });
  EXPECT_LE(worst, decel / r.cfg.servo_hz * 1.0001);
  EXPECT_GT(worst, 0.9 * decel / r.cfg.servo_hz);  // at the maximum deceleration
  a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::fault);
  EXPECT_FALSE(bridge(r, 0));
  EXPECT_EQ(r.sim.last_out.pwm_duty[0], 0);
  r.run(0.3);  // the drive wheel takes 0.25 s to stop from 15 rad/s
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    EXPECT_FALSE(bridge(r, i)) << i;
    EXPECT_EQ(r.c.status().axes[i].state, DriveState::fault) << i;
  }
  // Latched: a clear while the host is still silent leaves the fault in place.
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.01);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::fault);
  EXPECT_EQ(r.c.enable(AxisId::pan), CommandResult::faulted);
  // Heartbeats back, then clear: ready again.
  r.send_heartbeats = true;
  r.c.heartbeat();
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.01);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  EXPECT_EQ(r.axis(AxisId::pan).faults, 0u);
}

TEST(AxisFaults, HeartbeatIsNotNeededWhileNothingDrives) {
  Rig r;
  r.start();
  r.send_heartbeats = false;
  r.run(0.5);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  EXPECT_EQ(r.c.status().faults, 0u);
  // Enabling gives the host a fresh timeout.
  ASSERT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
  r.run(0.05);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::operating);
  r.run(0.1);
  EXPECT_NE(r.axis(AxisId::pan).faults & fault::heartbeat_lost, 0u);
}

TEST(AxisFaults, FollowingErrorDisablesAtOnce) {
  Rig r;
  r.start();
  r.enable_all();
  r.sim.motors[0].jammed = true;
  ASSERT_EQ(r.c.move_to(AxisId::pan, 1.0), CommandResult::ok);
  bool tripped = false;
  double prev_error = 0.0;
  r.run(0.5, [&] {
    const AxisStatus a = r.axis(AxisId::pan);
    if (!tripped && a.faults == 0) prev_error = a.reference_rad - a.position_rad;
    if (!tripped && a.faults != 0) {
      tripped = true;
      EXPECT_EQ(a.faults, fault::following_error);
      EXPECT_EQ(a.state, DriveState::fault);
      // The very tick that detected it wrote a zero duty with the bridge off.
      EXPECT_FALSE(bridge(r, 0));
      EXPECT_EQ(r.sim.last_out.pwm_duty[0], 0);
      // One tick before, the error was just below the limit.
      EXPECT_NEAR(prev_error, r.cfg.axes[0].following_error_rad, 1e-3);
    }
  });
  EXPECT_TRUE(tripped);
  // Other axes are unaffected.
  EXPECT_EQ(r.axis(AxisId::elevation).state, DriveState::operating);
  r.sim.motors[0].jammed = false;
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  EXPECT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
}

TEST(AxisFaults, EncoderJumpDownIsCaughtToo) {
  Rig r;
  r.start();
  r.enable_all();
  r.run(0.01);
  r.sim.encoder_glitch[2] = -5000;  // a jump down
  r.run(0.001);
  EXPECT_NE(r.axis(AxisId::vergence_left).faults & fault::encoder_jump, 0u);
  EXPECT_EQ(r.axis(AxisId::vergence_right).faults, 0u);
}

TEST(AxisFaults, EncoderJumpDisablesAndForgetsHoming) {
  Rig r;
  r.start();
  r.enable_all();
  r.run(0.01);
  r.sim.encoder_glitch[1] = 5000;  // the counter jumps by 5000 counts in one tick
  r.run(0.001);
  const AxisStatus a = r.axis(AxisId::elevation);
  EXPECT_EQ(a.state, DriveState::fault);
  EXPECT_NE(a.faults & fault::encoder_jump, 0u);
  EXPECT_FALSE(a.homed);
  EXPECT_FALSE(bridge(r, 1));
  EXPECT_EQ(r.c.clear_faults(AxisId::elevation), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::elevation).state, DriveState::disabled);
  EXPECT_EQ(r.c.enable(AxisId::elevation), CommandResult::not_homed);
  EXPECT_EQ(r.c.home(AxisId::elevation), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::elevation).state, DriveState::ready);
  EXPECT_EQ(r.c.enable(AxisId::elevation), CommandResult::ok);
}

TEST(AxisFaults, LimitSwitchHitWhileMovingIntoItStops) {
  Rig r;
  r.sim.limit_positive_rad[0] = 0.3;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.5), CommandResult::ok);
  double speed_at_hit = -1.0;
  r.run(0.5, [&] {
    const AxisStatus a = r.axis(AxisId::pan);
    if (speed_at_hit < 0.0 && a.faults != 0) speed_at_hit = a.reference_velocity_rad_s;
  });
  const AxisStatus a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::fault);
  EXPECT_EQ(a.faults, fault::limit_switch);
  // Controlled stop at the quick-stop deceleration: past the switch by about v²/2a.
  ASSERT_GT(speed_at_hit, 1.0);
  const double stop = speed_at_hit * speed_at_hit / (2.0 * r.cfg.axes[0].quick_stop_decel_rad_s2);
  EXPECT_GE(a.position_rad, 0.3);
  EXPECT_LE(a.position_rad, 0.3 + stop + 0.005);
  EXPECT_FALSE(bridge(r, 0));
  // Clear and move away from the switch: allowed even though the switch is still pressed.
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  ASSERT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.0), CommandResult::ok);
  r.run(0.6);
  EXPECT_EQ(r.axis(AxisId::pan).faults, 0u);
  EXPECT_NEAR(r.axis(AxisId::pan).position_rad, 0.0, 1e-3);
}

TEST(AxisFaults, EffortAtLimitTooLongDisables) {
  Rig r;
  r.cfg.axes[2].following_error_rad = 10.0;  // let the effort check be the one that trips
  r.cfg.axes[2].effort_timeout_s = 0.2;
  r.start();
  r.enable_all();
  r.sim.motors[2].jammed = true;
  ASSERT_EQ(r.c.move_to(AxisId::vergence_left, 0.5), CommandResult::ok);
  double first_saturated = -1.0, tripped_at = -1.0;
  double t = 0.0;
  r.run(1.0, [&] {
    t += 1.0 / r.cfg.servo_hz;
    const AxisStatus a = r.axis(AxisId::vergence_left);
    if (first_saturated < 0.0 && std::fabs(a.effort) >= r.cfg.axes[2].effort_limit - 1e-4) {
      first_saturated = t;
    }
    if (tripped_at < 0.0 && a.faults != 0) {
      tripped_at = t;
      // The tick that latches the fault already writes no drive.
      EXPECT_EQ(r.sim.last_out.pwm_duty[2], 0);
      EXPECT_EQ(r.sim.last_out.gpio_out & gpio_out::axis_enable(2), 0u);
    }
  });
  ASSERT_GT(first_saturated, 0.0);
  ASSERT_GT(tripped_at, 0.0);
  EXPECT_NEAR(tripped_at - first_saturated, 0.2, 0.002);
  EXPECT_EQ(r.axis(AxisId::vergence_left).faults, fault::effort_limit);
  EXPECT_EQ(r.axis(AxisId::vergence_left).state, DriveState::fault);
  EXPECT_EQ(r.sim.last_out.pwm_duty[2], 0);
}

TEST(AxisFaults, ParameterStoreCorruptBlocksEnableUntilCleared) {
  Rig r;
  r.start(fault::parameter_store_corrupt);
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    EXPECT_EQ(r.c.status().axes[i].state, DriveState::fault) << i;
  }
  EXPECT_EQ(r.c.enable(AxisId::pan), CommandResult::faulted);
  EXPECT_EQ(r.c.request_all(AxisRequest::clear_faults), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.c.status().faults, 0u);
  EXPECT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
}

TEST(AxisFaults, EmergencyStopDisablesEverythingUntilReleased) {
  Rig r;
  r.start();
  r.enable_all();
  r.sim.gpio_in = gpio_in::emergency_stop;
  r.run(0.001);
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    EXPECT_EQ(r.c.status().axes[i].state, DriveState::fault);
    EXPECT_FALSE(bridge(r, i));
  }
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::fault);  // still pressed
  r.sim.gpio_in = 0;
  EXPECT_EQ(r.c.clear_faults(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
}

TEST(AxisFaults, FaultNamesAndReactions) {
  for (std::uint32_t bit = 1; bit <= fault::stop_timeout; bit <<= 1) {
    EXPECT_STRNE(fault_name(bit), "unknown") << bit;
    EXPECT_STRNE(fault_description(bit), "unknown fault bit") << bit;
  }
  EXPECT_EQ(fault_reaction(fault::heartbeat_lost), FaultReaction::controlled_stop);
  EXPECT_EQ(fault_reaction(fault::following_error), FaultReaction::disable_now);
  EXPECT_STREQ(fault_name(1u << 20), "unknown");
}

TEST(AxisStates, DisableAndTransitions) {
  Rig r;
  r.start();
  EXPECT_EQ(r.c.quick_stop(AxisId::pan), CommandResult::invalid_state);
  EXPECT_EQ(r.c.disable(AxisId::pan), CommandResult::ok);  // already off
  r.enable_all();
  EXPECT_TRUE(bridge(r, 0));
  EXPECT_EQ(r.c.disable(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  EXPECT_FALSE(bridge(r, 0));
  EXPECT_EQ(r.c.quick_stop(AxisId::elevation), CommandResult::ok);
  r.run(0.001);
  EXPECT_EQ(r.c.home(AxisId::elevation), CommandResult::invalid_state);  // quick_stop
  EXPECT_STREQ(to_string(DriveState::fault_reaction), "fault_reaction");
}

// `vergence head home` on an enabled head: an operating axis at rest homes without being
// disabled first (its bridge stays on, so nothing sags) and operates again once homed; while
// a motion runs the request is refused as busy.
TEST(AxisHoming, OperatingAxisHomesFromRestAndOperatesAgain) {
  Rig r;
  AxisConfig& pan = r.cfg.axes[0];
  pan.homing_method = HomingMethod::index_pulse;
  pan.homing_direction = -1;
  pan.homing_speed_rad_s = 0.2;
  pan.homing_offset_rad = 0.25;
  r.sim.index_at_rad[0] = -0.1;
  r.start();
  ASSERT_EQ(r.c.home(AxisId::pan), CommandResult::ok);
  r.run(1.5);
  ASSERT_EQ(r.axis(AxisId::pan).state, DriveState::ready);
  ASSERT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.4), CommandResult::ok);
  r.run(0.01);
  EXPECT_EQ(r.c.home(AxisId::pan), CommandResult::busy);  // moving
  r.run(0.5);
  ASSERT_EQ(r.c.home(AxisId::pan), CommandResult::ok);  // holding at 0.4
  r.run(0.01);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::homing);
  EXPECT_FALSE(r.axis(AxisId::pan).homed);
  bool bridge_always_on = true;
  r.run(2.0, [&] { bridge_always_on = bridge_always_on && bridge(r, 0); });
  EXPECT_TRUE(bridge_always_on);
  const AxisStatus a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::operating);
  EXPECT_TRUE(a.homed);
  EXPECT_EQ(a.faults, 0u);
  EXPECT_NEAR(a.position_rad - r.sim.motors[0].joint_rad(), 0.25 - (-0.1), 3e-4);
  // It holds (no ramp left running) and takes motions at once.
  EXPECT_EQ(r.axis(AxisId::pan).reference_velocity_rad_s, 0.0);
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.25), CommandResult::ok);
  r.run(0.5);
  EXPECT_NEAR(r.sim.motors[0].joint_rad(), -0.1, 5e-4);
}

// Homing method none on an operating axis re-zeroes where it holds, without a step.
TEST(AxisHoming, MethodNoneRezeroesAnOperatingAxisInPlace) {
  Rig r;
  r.cfg.axes[1].homing_offset_rad = 0.1;
  r.start();
  r.enable_all();
  ASSERT_EQ(r.c.move_to(AxisId::elevation, 0.3), CommandResult::ok);
  r.run(0.5);
  const double joint = r.sim.motors[1].joint_rad();
  ASSERT_EQ(r.c.home(AxisId::elevation), CommandResult::ok);
  r.run(0.2);
  const AxisStatus a = r.axis(AxisId::elevation);
  EXPECT_EQ(a.state, DriveState::operating);
  EXPECT_EQ(a.faults, 0u);
  EXPECT_NEAR(a.position_rad, 0.1, 2e-4);
  EXPECT_NEAR(r.sim.motors[1].joint_rad(), joint, 2e-4);
}

// A homing search turns the bridge on, so like enabling it gives the host a fresh heartbeat
// timeout: a host that sent its last heartbeat a while ago is not faulted on the first tick.
TEST(AxisHoming, HomingStartsTheWatchdogAfresh) {
  Rig r;
  r.cfg.axes[0].homing_method = HomingMethod::index_pulse;
  r.cfg.axes[0].homing_speed_rad_s = 0.2;
  r.sim.index_at_rad[0] = -0.5;  // far: the search outlasts the timeout
  r.start();
  r.send_heartbeats = false;
  r.run(0.5);
  ASSERT_EQ(r.c.home(AxisId::pan), CommandResult::ok);
  r.run(0.05);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::homing);
  EXPECT_EQ(r.axis(AxisId::pan).faults, 0u);
  r.run(0.2);  // no heartbeat since: the watchdog stops the search
  EXPECT_NE(r.axis(AxisId::pan).faults & fault::heartbeat_lost, 0u);
}

// Homing on the index pulse: the search runs at the homing speed in the homing direction;
// the index position becomes homing_offset.
TEST(AxisHoming, IndexPulseSetsTheOffset) {
  Rig r;
  AxisConfig& pan = r.cfg.axes[0];
  pan.homing_method = HomingMethod::index_pulse;
  pan.homing_direction = -1;
  pan.homing_speed_rad_s = 0.2;
  pan.homing_offset_rad = 0.25;
  r.sim.index_at_rad[0] = -0.1;  // physical position of the index
  r.start();
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::disabled);
  EXPECT_EQ(r.c.enable(AxisId::pan), CommandResult::not_homed);
  ASSERT_EQ(r.c.home(AxisId::pan), CommandResult::ok);
  r.run(0.01);
  EXPECT_EQ(r.axis(AxisId::pan).state, DriveState::homing);
  EXPECT_LT(r.axis(AxisId::pan).reference_velocity_rad_s, 0.0);
  r.run(1.5);
  AxisStatus a = r.axis(AxisId::pan);
  EXPECT_EQ(a.state, DriveState::ready);
  EXPECT_TRUE(a.homed);
  // Joint frame: the index (physically at -0.1) now reads 0.25.
  const double offset = a.position_rad - r.sim.motors[0].joint_rad();
  EXPECT_NEAR(offset, 0.25 - (-0.1), 3e-4);  // the sim's index is ±2e-4 rad wide
  // Enable and move to the index position in the new frame.
  ASSERT_EQ(r.c.enable(AxisId::pan), CommandResult::ok);
  r.run(0.001);
  ASSERT_EQ(r.c.move_to(AxisId::pan, 0.25), CommandResult::ok);
  r.run(0.5);
  EXPECT_NEAR(r.sim.motors[0].joint_rad(), -0.1, 5e-4);
}

TEST(AxisHoming, LimitSwitchHoming) {
  Rig r;
  AxisConfig& el = r.cfg.axes[1];
  el.homing_method = HomingMethod::limit_negative;
  el.homing_direction = -1;
  el.homing_speed_rad_s = 0.5;
  el.homing_offset_rad = -1.0;
  r.sim.limit_negative_rad[1] = -0.4;
  r.start();
  ASSERT_EQ(r.c.home(AxisId::elevation), CommandResult::ok);
  r.run(2.0);
  const AxisStatus a = r.axis(AxisId::elevation);
  EXPECT_EQ(a.state, DriveState::ready);
  EXPECT_EQ(a.faults, 0u);
  EXPECT_NEAR(a.position_rad - r.sim.motors[1].joint_rad(), -1.0 - (-0.4), 2e-3);
}

TEST(AxisHoming, FailsAfterMaxTravel) {
  Rig r;
  AxisConfig& el = r.cfg.axes[1];
  el.homing_method = HomingMethod::limit_negative;
  el.homing_speed_rad_s = 1.0;
  el.homing_max_travel_rad = 0.3;  // no switch fitted in the sim
  r.start();
  ASSERT_EQ(r.c.home(AxisId::elevation), CommandResult::ok);
  r.run(1.0);
  const AxisStatus a = r.axis(AxisId::elevation);
  EXPECT_EQ(a.state, DriveState::fault);
  EXPECT_EQ(a.faults, fault::homing_failed);
  EXPECT_FALSE(a.homed);
  EXPECT_NEAR(r.sim.motors[1].joint_rad(), -0.3, 0.05);  // stopped soon after the travel
}

// The tick replays a started profile from its queue slot (no copy): the slot stays the
// profile's until the next motion takes over, so the main loop can queue
// kMotionQueueDepth - 1 motions behind a running one without touching it.
// An axis that is not fitted has no motor and, often, nothing on its encoder input: whatever
// that input reads and whatever is asked of it, it never drives, never faults, never leaves
// disabled (and lights no LED).
TEST(AxisNotFitted, NeverDrivesNorFaultsWhateverItsEncoderReads) {
  AxisConfig cfg;
  cfg.fitted = false;
  cfg.homing_method = HomingMethod::none;  // would be ready at once if it were fitted
  const AxisTuning tuning = derive_tuning(cfg, 10000.0);
  Axis a;
  a.reset(tuning, 0, true, 0);
  EXPECT_EQ(a.state(), DriveState::disabled);
  TickConditions c;
  std::uint16_t raw = 0;
  const AxisRequest requests[] = {AxisRequest::home, AxisRequest::enable, AxisRequest::quick_stop,
                                  AxisRequest::clear_faults};
  for (int k = 0; k < 4000; ++k) {
    if (k % 100 == 0) a.post_request(requests[(k / 100) % 4]);
    raw = static_cast<std::uint16_t>(raw + (k % 2 == 0 ? 32768u : 12345u));  // a floating input
    EXPECT_EQ(a.tick(raw, 0xFFFFFFFFu, 0, c), 0) << "tick " << k;
    ++c.tick;
    ASSERT_EQ(a.state(), DriveState::disabled) << "tick " << k;
    ASSERT_EQ(a.faults(), 0u) << "tick " << k;
    ASSERT_EQ(a.output_bits(), 0u) << "tick " << k;
  }
}

TEST(AxisMotionQueue, QueuedMotionsNeverOverwriteTheRunningProfile) {
  AxisConfig cfg;
  cfg.following_error_rad = 1e3;  // the encoder stands still while the reference moves
  cfg.effort_timeout_s = 1e3;
  const AxisTuning tuning = derive_tuning(cfg, 10000.0);
  Axis a;
  a.reset(tuning, 0, true, 0);
  TickConditions c;
  const auto tick = [&] {
    a.tick(0, 0, 0, c);
    ++c.tick;
  };
  ASSERT_TRUE(a.post_request(AxisRequest::enable));
  tick();
  ASSERT_EQ(a.state(), DriveState::operating);

  const auto plan = plan_move({0.0, 0.0}, 50000.0, cfg.limits_counts(), 10000.0);
  ASSERT_TRUE(plan.ok());
  const FixedProfile running = to_fixed(*plan.value);
  PendingMotion& first = a.next_motion_slot();
  first.profile = running;
  first.start_tick = c.tick;
  first.plan_id = 1;
  first.is_ramp = false;
  a.commit_motion();
  TrajectoryRunner replay;
  replay.start(running);
  tick();
  ASSERT_EQ(a.reference().mode(), TrajectoryRunner::Mode::profile);
  replay.step();

  // Queue motions far in the future whose profiles would jump if the running one were read
  // from their slots.
  const auto other = plan_move({-90000.0, 0.0}, -40000.0, cfg.limits_counts(), 10000.0);
  ASSERT_TRUE(other.ok());
  int queued = 0;
  while (!a.motion_queue_full() && queued < 10) {
    PendingMotion& m = a.next_motion_slot();
    m.profile = to_fixed(*other.value);
    m.start_tick = c.tick + 100000;
    m.plan_id = static_cast<std::uint32_t>(2 + queued);
    m.is_ramp = false;
    a.commit_motion();
    ++queued;
  }
  EXPECT_EQ(queued, 3);  // kMotionQueueDepth - 1: the running profile keeps its slot
  for (std::uint32_t k = 0; k < plan.value->total_ticks() + 10; ++k) {
    ASSERT_EQ(a.reference().position_q32(), replay.position_q32()) << "tick " << k;
    ASSERT_EQ(a.reference().velocity_q32(), replay.velocity_q32()) << "tick " << k;
    tick();
    replay.step();
  }
  EXPECT_EQ(a.reference().mode(), TrajectoryRunner::Mode::hold);
  EXPECT_EQ(a.reference().position_q32(), running.end_q32);
  EXPECT_EQ(a.plan_id(), 1u);
  EXPECT_TRUE(a.motion_queue_full());
}

}  // namespace
}  // namespace vergence::fw
