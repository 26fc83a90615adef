// The seam between the emulator and the firmware core it runs.
//
// The emulator owns time and the hardware (plant, flash, transports); the firmware core owns
// every decision. A Firmware is one power-on lifetime of the core: the emulator creates a new one
// at every power-on or reset (so nothing survives a reset that would not survive it on the
// board — only the flash does) and calls it as the board's interrupt and main loop would:
// servo_tick() once per servo period, poll() once between two ticks.
#pragma once

#include <array>
#include <functional>
#include <memory>

#include "headlink/image.hpp"
#include "vergence/fw/hal.hpp"

namespace vergence::emulator {

// What a running firmware asks of the hardware at the end of a main-loop pass: a software
// reset (the flash and the boot request survive it), or a reset into the bootloader.
enum class ResetRequest { none, reset, reset_into_bootloader };

class Firmware {
 public:
  virtual ~Firmware() = default;
  // The servo interrupt: reads ServoIo inputs, writes ServoIo outputs. Constant time.
  virtual void servo_tick() = 0;
  // One pass of the main loop: messages, planning, parameters, telemetry.
  virtual void poll() = 0;
  // Polled by the emulator after every poll().
  virtual ResetRequest reset_request() const { return ResetRequest::none; }
};

// What the (emulated) bootloader found in the application slot when it started the
// application: the image header's version and name.
struct BootedImage {
  headlink::image::Version version{};
  std::array<char, headlink::image::kNameBytes> name{};
};

// Creates the application firmware for one start over the given HAL (which outlives it).
using FirmwareFactory =
    std::function<std::unique_ptr<Firmware>(fw::Hal& hal, const BootedImage& image)>;

}  // namespace vergence::emulator
