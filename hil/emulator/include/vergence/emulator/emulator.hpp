// A head controller without hardware: the firmware core with its HAL bound to the plant, run in
// simulated lockstep time. One step() is one servo period:
//   1. faults due now start or end (plant faults act on the plant, link faults on the link);
//   2. the firmware's main loop runs once (poll), then its servo interrupt (servo_tick), which
//      samples the sensors as they are now and latches the PWM duties;
//   3. the plant advances one tick (its substeps) with those duties held;
//   4. a ground-truth row is written when one is due.
// Nothing waits on the wall clock except run_realtime(), which paces the same steps to it.
//
// At every start the emulated bootloader decides, as the board's does (bootloader.hpp): it
// starts the application (the FirmwareFactory's firmware, told the image's version) when the
// application slot holds a valid image and no BootEnter asked for the bootloader; otherwise it
// runs itself and serves the update messages. A fresh slot (all erased, no backing file) gets a
// stand-in image of the emulator's version, so that an emulator starts its application.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "vergence/emulator/bootloader.hpp"
#include "vergence/emulator/faults.hpp"
#include "vergence/emulator/firmware.hpp"
#include "vergence/emulator/flash.hpp"
#include "vergence/emulator/ground_truth.hpp"
#include "vergence/emulator/link.hpp"
#include "vergence/emulator/plant_hal.hpp"
#include "vergence/plant/plant.hpp"

namespace vergence::emulator {

struct EmulatorOptions {
  std::optional<std::uint64_t> seed;  // overrides the robot file's simulation.seed
  std::filesystem::path log_path;     // ground-truth CSV; empty: no log
  double log_rate_hz = 1000.0;        // rows per simulated second (≤ the servo rate)
  std::vector<FaultSpec> faults;
  double boot_time_s = 0.0;                   // after power-on/reset, time until the firmware runs
  std::size_t link_capacity = 256;            // frames in flight per direction
  std::size_t param_flash_bytes = 16 * 1024;  // one 16 KiB sector of the STM32F405
  std::filesystem::path param_flash_file;     // keeps the parameter sector between runs
  std::filesystem::path app_slot_file;        // keeps the application slot between runs
  bool blank_slot = false;  // leave an erased slot erased (the node starts in its bootloader)
  // The bootloader's identity in its Hello. It answers for the board whose slot it emulates
  // (board 1, the STM32F405 head controller), so images built for that board are accepted.
  std::uint8_t node_id = 10;
  headlink::image::Version version{VERGENCE_VERSION_MAJOR, VERGENCE_VERSION_MINOR,
                                   VERGENCE_VERSION_PATCH};  // the bootloader's, the stand-in's
};

class Emulator {
 public:
  // Throws std::invalid_argument (or plant::ConfigError for faults naming unknown axes).
  Emulator(plant::RobotParams robot, EmulatorOptions options, FirmwareFactory firmware);
  ~Emulator();
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;

  void step();
  void run_ticks(std::uint64_t ticks);
  void run_for_s(double seconds);
  // Paces steps to the steady clock for `seconds` (≤ 0: until `stop` becomes true); calls
  // `between` after every step (bridges to external transports pump there).
  void run_realtime(double seconds, const std::atomic<bool>& stop,
                    const std::function<void()>& between = {});

  // Power cycle now: the firmware instance is discarded, outputs go off, frames in flight are
  // lost; the firmware boots again after boot_time_s. The flash keeps its contents; a pending
  // request for the bootloader is lost (it lives in RAM).
  void power_cycle();
  // A software reset (what a firmware's reset_request() asks for): as a power cycle, but
  // frames already sent stay on the wire and the boot request survives.
  void software_reset(bool into_bootloader);

  std::uint64_t now_us() const { return plant_.time_us(); }
  std::uint64_t ticks() const { return plant_.ticks(); }
  bool firmware_running() const { return firmware_ != nullptr; }
  bool in_bootloader() const { return firmware_ != nullptr && in_bootloader_; }
  std::uint32_t power_ons() const { return power_ons_; }
  // Wall time run_realtime() let go by unsimulated because the emulator lagged too far behind.
  std::uint64_t realtime_slip_ns() const { return realtime_slip_ns_; }

  plant::Plant& plant() { return plant_; }
  PlantHal& hal() { return hal_; }
  InProcessLink& link() { return link_; }
  SimulatedFlash& flash() { return flash_; }
  SlotFlash& app_slot() { return app_slot_; }
  // The header of the image the application was started from (valid while it runs).
  const headlink::image::Header& running_image() const { return running_image_; }
  GroundTruthLog& log() { return log_; }
  const EmulatorOptions& options() const { return options_; }

 private:
  void apply_faults(double t_s);
  void set_fault(const FaultSpec& fault, bool active);
  void boot();
  void schedule_boot();

  EmulatorOptions options_;
  plant::Plant plant_;
  PlantHal hal_;
  InProcessLink link_;
  SimulatedFlash flash_;
  SlotFlash app_slot_;
  fw::Hal fw_hal_;  // handed to every firmware instance
  FirmwareFactory factory_;
  std::unique_ptr<Firmware> firmware_;
  GroundTruthLog log_;
  std::vector<bool> fault_active_;
  std::optional<std::uint64_t> boot_at_us_;  // pending boot after a power-on
  std::uint64_t log_every_ticks_ = 1;
  std::uint32_t power_ons_ = 0;
  std::uint64_t realtime_slip_ns_ = 0;
  bool boot_request_ = false;  // BootEnter's request, for the next start
  bool in_bootloader_ = false;
  headlink::image::Header running_image_{};
};

// The robot parameters with the seed override applied (what the Emulator runs).
plant::RobotParams with_seed(plant::RobotParams robot, const std::optional<std::uint64_t>& seed);

}  // namespace vergence::emulator
