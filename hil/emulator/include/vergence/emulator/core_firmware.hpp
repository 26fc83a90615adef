// The firmware core as the emulator's Firmware: fw::Controller servoing the plant and
// fw::Dispatcher serving headlink on the HAL's transport, booted as the board boots:
//   1. the parameter store is read from the (simulated) flash over the robot's defaults;
//   2. the boot counter is incremented and the store written back (so a reset shows);
//   3. the controller starts (parameter_store_corrupt raised if the store was bad);
//   4. the dispatcher sends Hello with the boot counter.
// BootEnter is accepted: 20 ms later (the ack must leave first, as on the board) the firmware
// asks the emulator for a reset into the bootloader (bootloader.hpp).
#pragma once

#include <memory>

#include "vergence/emulator/firmware.hpp"
#include "vergence/fw/controller.hpp"
#include "vergence/fw/dispatcher.hpp"
#include "vergence/fw/params.hpp"
#include "vergence/plant/params.hpp"

namespace vergence::emulator {

// The controller configuration that matches the robot: servo rate, encoder resolution and gear
// ratio of every axis, soft limits inside the limit switches, the vehicle geometry for the
// odometry, axes the robot lacks marked not fitted. Gains and speed limits stay the firmware's
// defaults (its parameters, not the plant's).
fw::ControllerConfig controller_config_for(const plant::RobotParams& robot);

class CoreFirmware final : public Firmware, private fw::BoardServices {
 public:
  CoreFirmware(fw::Hal& hal, const fw::ControllerConfig& defaults,
               const fw::NodeIdentity& identity = {});

  // Delay between BootEnter's ack and the reset into the bootloader (the board's too).
  static constexpr std::uint64_t kBootEnterDelayUs = 20'000;

  void servo_tick() override { controller_.tick(); }
  void poll() override;
  ResetRequest reset_request() const override { return reset_; }

  fw::Controller& controller() { return controller_; }
  const fw::Controller& controller() const { return controller_; }
  fw::Dispatcher& dispatcher() { return dispatcher_; }
  std::uint32_t boot_counter() const { return boot_counter_; }
  const fw::ParamLoadResult& param_load() const { return param_load_; }
  bool bootloader_requested() const { return bootloader_requested_; }

 private:
  bool enter_bootloader() override;

  fw::Hal hal_;
  fw::ControllerConfig config_;  // live: parameters write into it
  fw::ParamLoadResult param_load_{};
  std::uint32_t boot_counter_ = 0;
  fw::Controller controller_;
  fw::Dispatcher dispatcher_;
  bool bootloader_requested_ = false;
  std::uint64_t bootloader_at_us_ = 0;
  ResetRequest reset_ = ResetRequest::none;
};

// A factory for Emulator: each power-on builds a fresh CoreFirmware with this configuration.
// Its Hello reports `identity` with the firmware version of the image the bootloader started.
// `last` (optional) is set to the instance that is running, for tests to reach its controller.
FirmwareFactory core_firmware(fw::ControllerConfig config, CoreFirmware** last = nullptr,
                              fw::NodeIdentity identity = {});

}  // namespace vergence::emulator
