// Each injected plant fault gets the firmware's documented reaction (firmware/core faults.hpp)
// and nothing unsafe happens: the axis ends disabled, its true travel stays bounded, and it
// does not move until the fault is cleared. A reset shows as a new power-on.
#include <gtest/gtest.h>

#include <cmath>

#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

using fw::AxisId;

EmulatorOptions with_fault(const std::string& flag) {
  EmulatorOptions o;
  o.faults.push_back(parse_fault_flag(flag));
  return o;
}

TEST(Faults, EncoderGlitchTripsEncoderJumpAndTheAxisStops) {
  HilRig rig(robot_at_zero(), with_fault("encoder_glitch,axis=pan,counts=5000,start_s=0.1"));
  rig.enable_all();
  rig.run(0.2);
  const auto s = rig.status(AxisId::pan);
  EXPECT_NE(s.faults & fw::fault::encoder_jump, 0U);
  EXPECT_EQ(s.state, fw::DriveState::fault);
  EXPECT_FALSE(s.homed);  // the position is no longer trusted
  EXPECT_NEAR(rig.angle(AxisId::pan), 0.0, 0.005);
  EXPECT_EQ(rig.status(AxisId::elevation).state, fw::DriveState::operating);  // others unaffected
}

// The firmware sees no motion, so the loop drives harder until the following error trips;
// then the bridge goes off at once and is never driven again. Note: with the bridge off the pan
// coasts — from the ~6 rad/s it reached, friction alone does not stop it before its end stop
// (dead_encoder_true_travel_rad records how far it went). That is the documented reaction
// ("disable now"); whether it should brake instead is a firmware question (see the report).
TEST(Faults, DeadEncoderDuringAMoveTripsFollowingErrorAndTheBridgeStaysOff) {
  HilRig rig(robot_at_zero(), with_fault("encoder_dead,axis=pan,start_s=0.05"));
  rig.enable_all();
  rig.run(0.05);
  ASSERT_EQ(rig.ctl().move_to(AxisId::pan, 1.0), fw::CommandResult::ok);
  double t_s = 0.0, fault_s = -1.0, max_travel = 0.0, max_speed = 0.0;
  bool driven_after_fault = false;
  rig.run(1.5, [&] {
    t_s += 1e-4;
    const auto st = rig.status(AxisId::pan);
    const auto& axis = rig.truth(AxisId::pan);
    max_travel = std::max(max_travel, std::abs(axis.state().output_angle_rad));
    max_speed = std::max(max_speed, std::abs(axis.state().output_speed_rad_s));
    if (st.faults != 0U && fault_s < 0.0) fault_s = t_s;
    if (fault_s > 0.0 && t_s > fault_s + 1e-4 && axis.bridge_enabled()) driven_after_fault = true;
  });
  const auto s = rig.status(AxisId::pan);
  EXPECT_NE(s.faults & fw::fault::following_error, 0U) << s.faults;
  EXPECT_EQ(s.state, fw::DriveState::fault);
  ASSERT_GT(fault_s, 0.0);
  EXPECT_LT(fault_s, 0.050);  // within 50 ms of the move's start
  EXPECT_FALSE(driven_after_fault);
  RecordProperty("dead_encoder_fault_after_ms", std::to_string(fault_s * 1e3));
  RecordProperty("dead_encoder_true_travel_rad", std::to_string(max_travel));
  RecordProperty("dead_encoder_peak_speed_rad_s", std::to_string(max_speed));
}

TEST(Faults, MotorJamFaultsTheAxisAndTheBridgeGoesOff) {
  HilRig rig(robot_at_zero(), with_fault("motor_jam,axis=vergence_left,start_s=0.02"));
  rig.enable_all();
  ASSERT_EQ(rig.ctl().move_to(AxisId::vergence_left, 0.5), fw::CommandResult::ok);
  rig.run(1.0);
  const auto s = rig.status(AxisId::vergence_left);
  EXPECT_NE(s.faults & (fw::fault::following_error | fw::fault::effort_limit), 0U) << s.faults;
  EXPECT_EQ(s.state, fw::DriveState::fault);
  EXPECT_FALSE(rig.truth(AxisId::vergence_left).bridge_enabled());
  EXPECT_EQ(rig.truth(AxisId::vergence_left).state().current_a, 0.0);
}

TEST(Faults, StuckLimitSwitchStopsMotionIntoItButAllowsMotionAway) {
  HilRig rig(robot_at_zero(), with_fault("limit_stuck,axis=pan,switch=max,state=active,start_s=0"));
  rig.enable_all();
  ASSERT_EQ(rig.ctl().move_to(AxisId::pan, 0.5), fw::CommandResult::ok);
  rig.run(0.3);
  auto s = rig.status(AxisId::pan);
  EXPECT_NE(s.faults & fw::fault::limit_switch, 0U);
  EXPECT_EQ(s.state, fw::DriveState::fault);
  EXPECT_LT(rig.angle(AxisId::pan), 0.1);
  ASSERT_EQ(rig.ctl().clear_faults(AxisId::pan), fw::CommandResult::ok);
  rig.run(0.002);
  ASSERT_EQ(rig.ctl().enable(AxisId::pan), fw::CommandResult::ok);
  rig.run(0.002);
  const double from = rig.angle(AxisId::pan);
  ASSERT_EQ(rig.ctl().move_to(AxisId::pan, rig.status(AxisId::pan).position_rad - 0.3),
            fw::CommandResult::ok);
  rig.run(0.3);
  EXPECT_NEAR(rig.angle(AxisId::pan), from - 0.3, 0.003);
  EXPECT_EQ(rig.status(AxisId::pan).faults, 0U);
}

TEST(Faults, ResetRestartsTheFirmwareWithEverythingOffAndIsCounted) {
  HilRig rig(robot_at_zero(), with_fault("reset,start_s=0.2"));
  rig.enable_all();
  ASSERT_EQ(rig.ctl().move_to(AxisId::pan, 0.4), fw::CommandResult::ok);
  EXPECT_EQ(rig.emu->power_ons(), 1U);
  rig.run(0.3);
  EXPECT_EQ(rig.emu->power_ons(), 2U);
  // A fresh firmware instance: its tick counter started at the reset, 0.1 s ago.
  EXPECT_NEAR(static_cast<double>(rig.ctl().tick_count()), 1000.0, 25.0);
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    // Homing "none" makes the power-on position the zero, so the axes come up ready, bridge off.
    EXPECT_FALSE(fw::bridge_on(rig.ctl().status().axes[i].state)) << i;
    EXPECT_FALSE(rig.plant().axis(i).bridge_enabled()) << i;
  }
  // The counters restarted at the present position: the firmware sees 0 where pan stands now.
  const double stood = rig.angle(AxisId::pan);
  EXPECT_GT(stood, 0.05);
  EXPECT_NEAR(rig.status(AxisId::pan).position_rad, 0.0, 1e-3);
  rig.run(0.3);
  EXPECT_NEAR(rig.angle(AxisId::pan), stood, 0.02);  // coasted to rest, never driven again
}

}  // namespace
}  // namespace vergence::emulator::test
