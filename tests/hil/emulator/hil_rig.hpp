// The emulator with the real firmware core on the default robot, as the closed-loop tests use
// it: the host's heartbeat every 10 ms (as headlink's Heartbeat would), helpers to read the
// ground truth of an axis.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>

#include "headlink/messages.hpp"
#include "vergence/emulator/core_firmware.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/plant/config.hpp"

namespace vergence::emulator::test {

inline plant::RobotParams default_robot() {
  return plant::load_robot_config(plant::default_robot_config_path(VERGENCE_SOURCE_DIR));
}

// The default robot with every axis powered on at zero, so that the firmware's zero (it homes
// by "none": the power-on position) is the true zero.
inline plant::RobotParams robot_at_zero() {
  plant::RobotParams robot = default_robot();
  for (auto& a : robot.axes)
    a.initial_position_rad = 0.0;
  return robot;
}

struct HilRig {
  explicit HilRig(plant::RobotParams robot = robot_at_zero(), EmulatorOptions options = {},
                  const std::function<void(fw::ControllerConfig&)>& tune = {})
      : config(controller_config_for(robot)) {
    if (tune) tune(config);
    emu = std::make_unique<Emulator>(std::move(robot), std::move(options),
                                     core_firmware(config, &firmware));
  }

  fw::ControllerConfig config;
  CoreFirmware* firmware = nullptr;  // the running instance (changes at a reset)
  std::unique_ptr<Emulator> emu;
  bool send_heartbeats = true;

  fw::Controller& ctl() { return firmware->controller(); }
  plant::Plant& plant() { return emu->plant(); }
  const plant::Axis& truth(fw::AxisId a) {
    return plant().axis(*emu->hal().plant_axis(fw::axis_index(a)));
  }
  double angle(fw::AxisId a) { return truth(a).state().output_angle_rad; }
  fw::AxisStatus status(fw::AxisId a) { return ctl().status().axes[fw::axis_index(a)]; }

  void run(double seconds, const std::function<void()>& each_tick = {}) {
    const auto ticks = static_cast<std::uint64_t>(std::llround(seconds * config.servo_hz));
    for (std::uint64_t k = 0; k < ticks; ++k) {
      if (send_heartbeats && emu->firmware_running() && emu->ticks() % 100 == 0) ctl().heartbeat();
      emu->step();
      if (each_tick) each_tick();
    }
  }
  void enable_all() {
    ASSERT_EQ(ctl().request_all(fw::AxisRequest::enable), fw::CommandResult::ok);
    run(0.002);
    for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
      ASSERT_EQ(ctl().status().axes[i].state, fw::DriveState::operating) << "axis " << i;
    }
  }
};

// Sends one headlink message from the host's end of the in-process link.
template <class M>
void host_send(HilRig& rig, const M& m) {
  std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
  const auto n = headlink::encode(m, buf);
  ASSERT_TRUE(n.ok());
  rig.emu->link().host_send(static_cast<std::uint8_t>(M::kInfo.id),
                            std::span<const std::uint8_t>(buf.data(), n.value));
}

}  // namespace vergence::emulator::test
