// The seam between the emulator and the firmware core it runs.
//
// The emulator owns time and the hardware (plant, flash, transports); the firmware core owns
// every decision. A Firmware is one power-on lifetime of the core: the emulator creates a new one
// at every power-on or reset (so nothing survives a reset that would not survive it on the
// board — only the flash does) and calls it as the board's interrupt and main loop would:
// servo_tick() once per servo period, poll() once between two ticks.
#pragma once

#include <functional>
#include <memory>

#include "vergence/fw/hal.hpp"

namespace vergence::emulator {

class Firmware {
 public:
  virtual ~Firmware() = default;
  // The servo interrupt: reads ServoIo inputs, writes ServoIo outputs. Constant time.
  virtual void servo_tick() = 0;
  // One pass of the main loop: messages, planning, parameters, telemetry.
  virtual void poll() = 0;
};

// Creates the firmware for one power-on over the given HAL (which outlives it).
using FirmwareFactory = std::function<std::unique_ptr<Firmware>(fw::Hal& hal)>;

}  // namespace vergence::emulator
