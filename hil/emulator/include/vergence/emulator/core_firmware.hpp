// The firmware core (vergence::fw::Controller) as the emulator's Firmware, configured for the
// robot it is attached to.
//
// Seam: the core's headlink dispatcher has not landed yet, so poll() runs the controller's
// main-loop upkeep only and messages on the link are not yet served; tests drive the controller
// through controller() (the same calls the dispatcher will make). When the dispatcher lands,
// poll() hands it the link (fw::Transport) and nothing else here changes.
#pragma once

#include <memory>

#include "vergence/emulator/firmware.hpp"
#include "vergence/fw/controller.hpp"
#include "vergence/plant/params.hpp"

namespace vergence::emulator {

// The controller configuration that matches the robot: servo rate, encoder resolution and gear
// ratio of every axis, soft limits inside the limit switches, the vehicle geometry for the
// odometry, axes the robot lacks marked not fitted. Gains and speed limits stay the firmware's
// defaults (its parameters, not the plant's).
fw::ControllerConfig controller_config_for(const plant::RobotParams& robot);

class CoreFirmware final : public Firmware {
 public:
  CoreFirmware(fw::Hal& hal, const fw::ControllerConfig& config);

  void servo_tick() override { controller_.tick(); }
  void poll() override { controller_.service(); }

  fw::Controller& controller() { return controller_; }
  const fw::Controller& controller() const { return controller_; }

 private:
  fw::Hal hal_;
  fw::Controller controller_;
};

// A factory for Emulator: each power-on builds a fresh CoreFirmware with this configuration.
// `last` (optional) is set to the instance that is running, for tests to reach its controller.
FirmwareFactory core_firmware(fw::ControllerConfig config, CoreFirmware** last = nullptr);

}  // namespace vergence::emulator
