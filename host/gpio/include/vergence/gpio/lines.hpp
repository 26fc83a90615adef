// Named GPIO lines of the robot PC through libgpiod (1.6 C++ API, as on Debian 12):
//   - camera_trigger: an output pulsed once per stereo frame (the firmware latches the head's
//     encoder positions on the edge, so each image carries the head angles at exposure);
//   - estop: an input whose active edge must stop all motion at once and be reported;
//   - head_reset and head_boot0: outputs to the head controller's NRST and BOOT0 pins, to reset
//     it and to start its ROM DFU bootloader for recovery.
// Lines come from config (YAML, the `gpio:` section of a robot file), each as a chip and a line
// offset or line name, with its polarity.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

namespace YAML {
class Node;
}

namespace vergence::gpio {

class GpioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where one line is and how it is wired.
struct LineConfig {
  std::string chip;                // "gpiochip0", "/dev/gpiochip0" or a chip label
  std::optional<unsigned> offset;  // the line's offset on the chip ...
  std::string line_name;           // ... or its name (from the device tree / gpio-line-names)
  bool active_low = false;         // the line's physical level is low when "active"
};

struct GpioConfig {
  std::optional<LineConfig> camera_trigger;
  std::chrono::microseconds trigger_pulse{100};  // width of one trigger pulse
  std::optional<LineConfig> estop;               // active = e-stop pressed
  std::optional<LineConfig> head_reset;          // active = head controller held in reset
  std::optional<LineConfig> head_boot0;          // active = BOOT0 high (ROM bootloader)
  std::chrono::milliseconds reset_hold{20};      // how long reset is held low
};

// Reads the `gpio:` mapping, e.g.
//   gpio:
//     camera_trigger: {chip: gpiochip0, line: 17}
//     trigger_pulse_us: 100
//     estop: {chip: gpiochip0, line: ESTOP_N, active_low: true}
//     head_reset: {chip: gpiochip0, line: 22, active_low: true}
//     head_boot0: {chip: gpiochip0, line: 23}
// Throws GpioError naming `source` (a file name, for messages), the key and what was expected.
GpioConfig parse_gpio_config(const YAML::Node& gpio, const std::string& source);
// The gpio section of a robot file's text (empty when it has none); throws GpioError.
GpioConfig parse_gpio_text(const std::string& yaml_text, const std::string& source);
GpioConfig load_gpio_config(const std::string& yaml_file);

// One requested output line. Values are logical (true = active), polarity applied by libgpiod.
class OutputLine {
 public:
  OutputLine(const LineConfig& config, const std::string& consumer, bool initial_active);
  ~OutputLine();
  OutputLine(const OutputLine&) = delete;
  OutputLine& operator=(const OutputLine&) = delete;

  void set(bool active);
  bool get() const;
  const std::string& description() const { return description_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string description_;
};

// The camera trigger: one pulse per frame, counted.
class CameraTrigger {
 public:
  CameraTrigger(const LineConfig& config, std::chrono::microseconds pulse_width);
  // Starts a pulse (line active) and returns its number (1, 2, ...); end_pulse() ends it. A
  // frame loop calls end_pulse() when its clock says the width has passed.
  std::uint64_t begin_pulse();
  void end_pulse();
  // A whole pulse for callers without a loop: active, hold the width (a timed output, not a wait
  // for an event), inactive.
  std::uint64_t pulse();
  std::uint64_t pulses() const { return pulses_; }
  std::chrono::microseconds pulse_width() const { return width_; }

 private:
  OutputLine line_;
  std::chrono::microseconds width_;
  std::uint64_t pulses_ = 0;
};

// An edge on the e-stop line.
struct EstopEvent {
  bool engaged = false;                  // true: the e-stop became active (pressed)
  std::chrono::nanoseconds timestamp{};  // the kernel's time of the edge
};

// Watches the e-stop input on its own thread (woken by the kernel's line events, never by a
// timer) and calls `on_edge` from that thread for each edge: the caller stops all motion there
// (and reports). engaged() gives the current state at any time.
class EstopMonitor {
 public:
  using Callback = std::function<void(const EstopEvent&)>;
  EstopMonitor(const LineConfig& config, Callback on_edge);
  ~EstopMonitor();
  EstopMonitor(const EstopMonitor&) = delete;
  EstopMonitor& operator=(const EstopMonitor&) = delete;

  bool engaged() const;
  std::uint64_t edges() const { return edges_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::uint64_t> edges_{0};
  std::thread thread_;
};

// The head controller's reset and BOOT0 lines.
class HeadRecovery {
 public:
  HeadRecovery(const LineConfig& reset, const std::optional<LineConfig>& boot0,
               std::chrono::milliseconds reset_hold);
  // Pulses reset with BOOT0 inactive: the head controller restarts its application.
  void reset_to_application();
  // Drives BOOT0 active and pulses reset: the MCU starts its ROM (USB DFU) bootloader. BOOT0
  // stays active until release_boot0(), so that a second reset also lands in the bootloader.
  void reset_to_rom_bootloader();
  void release_boot0();
  bool boot0_active() const;

 private:
  void pulse_reset();
  OutputLine reset_;
  std::optional<OutputLine> boot0_;
  std::chrono::milliseconds hold_;
};

}  // namespace vergence::gpio
