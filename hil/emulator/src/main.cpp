// vergence-hil: a head controller without hardware. Runs the firmware core on the plant of a
// robot file, in simulated time as fast as the CPU allows or paced to real time, serving
// headlink on a pty, a serial line, a SocketCAN interface or a USB FunctionFS gadget (the
// bootloader's update messages included), and writes the ground truth.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/emulator/can_bridge.hpp"
#include "vergence/emulator/core_firmware.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/emulator/faults.hpp"
#include "vergence/emulator/stream_bridge.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/transport/functionfs.hpp"
#include "vergence/transport/serial.hpp"
#include "vergence/transport/socketcan.hpp"

namespace {

std::atomic<bool> g_stop{false};

// The config folder: $VERGENCE_CONFIG when set, else the source tree's config/ (a compile-time
// path), so that the default robot file is found from any working directory.
std::filesystem::path config_dir() {
  if (const char* env = std::getenv("VERGENCE_CONFIG"); env != nullptr && *env != '\0') return env;
  return VERGENCE_CONFIG_DIR;
}

// A number option that must be finite and >= 0 (> 0 when `strict`). CLI11's own
// NonNegativeNumber lets NaN through (every comparison with NaN is false): `--duration nan`
// made the emulator spin at full CPU. CLI11 puts the option's name before the message.
CLI::Validator finite_non_negative(bool strict) {
  return CLI::Validator(
      [strict](const std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
          return "expected a number, got '" + text + "'";
        }
        if (!std::isfinite(v) || (strict ? v <= 0.0 : v < 0.0)) {
          return std::string("expected a finite number ") + (strict ? "> 0" : ">= 0") + ", got '" +
                 text + "'";
        }
        return {};
      },
      strict ? "NUMBER > 0" : "NUMBER >= 0");
}

// An unsigned integer option: digits only, so that "-1" does not wrap to 2^64 - 1.
CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](const std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
          return "expected an unsigned integer, got '" + text + "'";
        }
        if (text.size() > 20 || (text.size() == 20 && text > "18446744073709551615")) {
          return "expected an unsigned integer below 2^64, got '" + text + "'";
        }
        return {};
      },
      "UINT");
}

void on_signal(int /*signal*/) {
  g_stop.store(true);
}

constexpr const char* kDescription =
    R"(vergence-hil: the head controller's firmware core running against motor and vehicle models.

Time is simulated: every servo tick (10 kHz by default) the firmware samples the plant's
encoders and switches and sets the PWM duties, and the plant advances by its substeps. Without
a transport it runs as fast as the CPU allows for --duration seconds (a test or a report);
with --pty, --serial or --ffs it serves headlink (COBS + CRC-32 stream framing), with --can
IFACE headlink's CAN transfers (classic or FD, as the interface's MTU allows), and runs paced to
the wall clock (--realtime is implied) until SIGINT/SIGTERM, or for --duration seconds if given.
The default robot file is robot/default.yaml in $VERGENCE_CONFIG when set, else in the source
tree's config/ folder, so vergence-hil starts from any working directory.

Ground truth (--log FILE): CSV, '#' comment lines first, then one row per 1/--log-rate s:
  time_us, then per axis <axis>_rad, <axis>_rad_s, <axis>_a, <axis>_duty, then the vehicle's
  x_m, z_m, heading_rad (world frame: x left, z forward, heading from +z towards +x),
  distance_m, and the events (boot, reset, start:/end:<fault>) since the previous row.
The same seed gives a byte-identical log.

Bootloader: BootEnter reboots the node into the head controller's bootloader (the board's own
update logic over an emulated application slot), which takes `vergence head flash`; after a
verified update the firmware core starts again reporting the image's version. --app-slot FILE
keeps the slot between runs; --blank-slot starts without an application (in the bootloader).
)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription, "vergence-hil"};
  const std::filesystem::path default_robot = config_dir() / "robot" / "default.yaml";
  std::string robot_path = default_robot.string();
  std::optional<std::uint64_t> seed;
  // Unset: a served emulator (--pty, --serial, --can, --ffs) runs until SIGINT/SIGTERM; one
  // without a transport runs 10 simulated seconds.
  std::optional<double> duration_opt;
  bool realtime = false;
  std::string log_path;
  double log_rate_hz = 1000.0;
  std::string faults_path;
  std::vector<std::string> fault_flags;
  double boot_time_s = 0.0;
  std::string flash_path;
  std::string app_slot_path;
  bool blank_slot = false;
  bool pty = false;
  std::string serial_path;
  std::string ffs_dir;
  std::string can_iface;
  int node_id = 10;

  app.add_option("--robot", robot_path,
                 "robot file (YAML); the default is robot/default.yaml in $VERGENCE_CONFIG, else "
                 "in the source tree's config/")
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of every noise source (overrides simulation.seed)")
      ->check(unsigned_integer());
  app.add_option("--duration", duration_opt,
                 "simulated seconds to run; 0 = until interrupted (SIGINT/SIGTERM) [default: "
                 "until interrupted when serving (--pty, --serial, --can, --ffs), else 10]")
      ->check(finite_non_negative(false));
  app.add_flag("--realtime", realtime, "pace the simulation to the wall clock");
  app.add_option("--log", log_path, "write the ground truth to this CSV file");
  app.add_option("--log-rate", log_rate_hz, "ground-truth rows per simulated second")
      ->capture_default_str()
      ->check(finite_non_negative(true));
  app.add_option("--faults", faults_path, "fault schedule (YAML list under 'faults:')");
  app.add_option("--fault", fault_flags, "one fault, KIND,key=value,... (repeatable; see below)");
  app.add_option("--boot-time", boot_time_s, "seconds from power-on/reset until the firmware runs")
      ->capture_default_str()
      ->check(finite_non_negative(false));
  app.add_option("--flash", flash_path,
                 "keep the parameter sector (boot counter, parameters) in this file");
  app.add_option("--app-slot", app_slot_path,
                 "keep the application slot (what `vergence head flash` writes) in this file");
  app.add_flag("--blank-slot", blank_slot,
               "start with an erased application slot: the node waits in its bootloader");
  app.add_flag("--pty", pty, "serve headlink on a new pseudo-terminal (its path is printed)");
  app.add_option("--serial", serial_path, "serve headlink on this serial device");
  app.add_option("--ffs", ffs_dir,
                 "serve headlink as a USB device through the FunctionFS mount DIR");
  app.add_option("--can", can_iface,
                 "serve headlink on this SocketCAN interface (CAN FD if its MTU is 72)");
  app.add_option("--node-id", node_id, "headlink node id")
      ->capture_default_str()
      ->check(CLI::Range(1, 126));
  app.footer(vergence::emulator::fault_help());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help ends with CLI11's success code; every other parse error is bad usage (2).
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool serving = pty || !serial_path.empty() || !ffs_dir.empty() || !can_iface.empty();
  const double duration_s = duration_opt.value_or(serving ? 0.0 : 10.0);

  using namespace vergence;
  try {
    const plant::RobotParams robot = plant::load_robot_config(robot_path);
    emulator::EmulatorOptions options;
    options.seed = seed;
    options.log_path = log_path;
    options.log_rate_hz = log_rate_hz;
    options.boot_time_s = boot_time_s;
    options.param_flash_file = flash_path;
    if (!faults_path.empty()) options.faults = emulator::load_faults_yaml(faults_path);
    for (const auto& f : fault_flags)
      options.faults.push_back(emulator::parse_fault_flag(f));

    fw::NodeIdentity identity;
    identity.node_id = static_cast<std::uint8_t>(node_id);
    options.node_id = identity.node_id;
    options.app_slot_file = app_slot_path;
    options.blank_slot = blank_slot;
    emulator::Emulator emu(
        robot, options,
        emulator::core_firmware(emulator::controller_config_for(robot), nullptr, identity));

    std::unique_ptr<transport::StreamTransport> transport;
    if (pty) {
      transport::Pty p = transport::open_pty();
      std::printf("pty: %s\n", p.slave_path.c_str());
      std::fflush(stdout);
      transport = std::move(p.master);
    } else if (!serial_path.empty()) {
      transport = transport::SerialTransport::open(serial_path);
    } else if (!ffs_dir.empty()) {
      transport = transport::FunctionFsDevice::open(ffs_dir);
    }
    std::unique_ptr<transport::SocketCanTransport> can;
    if (!can_iface.empty()) {
      can = transport::SocketCanTransport::open(can_iface);
      std::printf("can: %s node %d (%s)\n", can_iface.c_str(), node_id,
                  can->fd_enabled() ? "CAN FD" : "classic CAN");
      std::fflush(stdout);
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    if (can) {
      emulator::CanBridge bridge(*can, emu.link(), identity.node_id);
      emu.run_realtime(duration_s, g_stop, [&] { bridge.pump(); });
      std::fprintf(stderr, "vergence-hil: %llu messages in, %llu out, %llu write failures\n",
                   static_cast<unsigned long long>(bridge.messages_in()),
                   static_cast<unsigned long long>(bridge.messages_out()),
                   static_cast<unsigned long long>(bridge.write_failures()));
    } else if (transport) {
      emulator::StreamBridge bridge(*transport, emu.link(), identity.node_id);
      emu.run_realtime(duration_s, g_stop, [&] { bridge.pump(emu.now_us()); });
      std::fprintf(stderr, "vergence-hil: %llu frames in, %llu out, %llu write failures\n",
                   static_cast<unsigned long long>(bridge.frames_in()),
                   static_cast<unsigned long long>(bridge.frames_out()),
                   static_cast<unsigned long long>(bridge.write_failures()));
    } else if (realtime) {
      emu.run_realtime(duration_s, g_stop);
    } else {
      if (duration_s <= 0.0) {
        std::fprintf(stderr, "vergence-hil: --duration 0 needs --realtime or a transport\n");
        return 2;
      }
      emu.run_for_s(duration_s);
    }
    std::fprintf(stderr, "vergence-hil: ran %.3f s simulated, %u power-on(s)\n",
                 static_cast<double>(emu.now_us()) * 1e-6, emu.power_ons());
  } catch (const plant::ConfigError& e) {
    std::fprintf(stderr, "vergence-hil: %s\n", e.what());
    if (robot_path == default_robot.string()) {
      std::fprintf(stderr,
                   "vergence-hil: that is the default robot file; give one with --robot FILE, "
                   "or set VERGENCE_CONFIG to the config folder that holds robot/default.yaml\n");
    }
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vergence-hil: %s\n", e.what());
    return 1;
  }
  return 0;
}
