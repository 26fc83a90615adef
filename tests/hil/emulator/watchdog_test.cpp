// Watchdog: when the host goes silent, every axis is stopped within the heartbeat timeout
// (100 ms) plus its deceleration time (10 % + 15 ms allowed for the speed loop to follow the
// stop ramp; "stopped" = below 2 % of the speed it had), and nothing moves again until the
// fault is cleared.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

using fw::AxisId;

TEST(Watchdog, HostSilenceStopsEveryAxisInTimeAndItStaysStoppedUntilCleared) {
  HilRig rig;
  rig.enable_all();
  const std::array<std::pair<AxisId, double>, 6> jog = {{{AxisId::pan, 2.0},
                                                         {AxisId::elevation, -1.0},
                                                         {AxisId::vergence_left, 1.0},
                                                         {AxisId::vergence_right, 1.0},
                                                         {AxisId::steering, 0.5},
                                                         {AxisId::drive, 10.0}}};
  for (const auto& [axis, v] : jog) {
    ASSERT_EQ(rig.ctl().set_velocity(axis, v), fw::CommandResult::ok) << fw::axis_index(axis);
  }
  rig.run(0.6);  // everything at speed (the drive ramps at 20 rad/s²)
  for (const auto& [axis, v] : jog) {
    ASSERT_NEAR(rig.truth(axis).state().output_speed_rad_s, v, 0.1 * std::abs(v))
        << fw::axis_index(axis);
  }
  // Host goes silent. The last heartbeat was sent at the last multiple of 10 ms.
  rig.send_heartbeats = false;
  const double last_heartbeat_s = static_cast<double>((rig.emu->ticks() - 1) / 100 * 100) / 1e4;
  const double silent_from_s = static_cast<double>(rig.emu->ticks()) / 1e4;
  std::array<double, 6> stopped_at{};
  stopped_at.fill(-1.0);
  double t_s = silent_from_s;
  rig.run(1.0, [&] {
    t_s += 1e-4;
    for (std::size_t i = 0; i < jog.size(); ++i) {
      // "Stopped": below 2 % of the speed it had (the firmware drops the bridge when its
      // reference reaches rest; friction takes the last few mrad/s).
      const double speed = std::abs(rig.truth(jog[i].first).state().output_speed_rad_s);
      if (speed > 0.02 * std::abs(jog[i].second)) {
        stopped_at[i] = -1.0;
      } else if (stopped_at[i] < 0.0) {
        stopped_at[i] = t_s;
      }
    }
  });
  for (std::size_t i = 0; i < jog.size(); ++i) {
    const auto& ac = rig.config.axes[fw::axis_index(jog[i].first)];
    const double decel_s = std::abs(jog[i].second) / ac.quick_stop_decel_rad_s2;
    // Spec: 100 ms timeout + the deceleration time, with 10 % and 15 ms allowed for the speed
    // loop to follow the stop ramp down.
    const double deadline_s =
        last_heartbeat_s + rig.config.heartbeat_timeout_s + 1.1 * decel_s + 0.015;
    RecordProperty(
        std::string("stop_after_timeout_ms_axis") + std::to_string(i),
        std::to_string((stopped_at[i] - last_heartbeat_s - rig.config.heartbeat_timeout_s) * 1e3));
    ASSERT_GT(stopped_at[i], 0.0) << "axis " << i << " never stopped";
    EXPECT_LE(stopped_at[i], deadline_s) << "axis " << i;
    EXPECT_NE(rig.status(jog[i].first).faults & fw::fault::heartbeat_lost, 0U) << "axis " << i;
  }
  // Heartbeats resume: still nothing moves (the fault is latched) for half a second.
  std::array<double, 6> rest{};
  for (std::size_t i = 0; i < jog.size(); ++i)
    rest[i] = rig.angle(jog[i].first);
  rig.send_heartbeats = true;
  for (const auto& [axis, v] : jog)
    rig.ctl().set_velocity(axis, v);  // refused: faulted
  rig.run(0.5);
  for (std::size_t i = 0; i < jog.size(); ++i) {
    EXPECT_NEAR(rig.angle(jog[i].first), rest[i], 1e-4) << "axis " << i << " moved while faulted";
  }
  // Cleared and enabled again, it moves on command.
  EXPECT_EQ(rig.ctl().request_all(fw::AxisRequest::clear_faults), fw::CommandResult::ok);
  rig.run(0.002);
  EXPECT_EQ(rig.ctl().request_all(fw::AxisRequest::enable), fw::CommandResult::ok);
  rig.run(0.002);
  ASSERT_EQ(rig.ctl().move_to(AxisId::pan, rest[0] - 0.2), fw::CommandResult::ok);
  rig.run(0.3);
  EXPECT_NEAR(rig.angle(AxisId::pan), rest[0] - 0.2, 0.002);
}

}  // namespace
}  // namespace vergence::emulator::test
