#include "vergence/emulator/emulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <utility>

namespace vergence::emulator {

plant::RobotParams with_seed(plant::RobotParams robot, const std::optional<std::uint64_t>& seed) {
  if (seed) robot.simulation.seed = *seed;
  return robot;
}

namespace {

std::vector<AxisNames> axis_names(const plant::Plant& plant) {
  std::vector<AxisNames> out;
  for (std::size_t i = 0; i < plant.axis_count(); ++i) {
    AxisNames n{plant.axis(i).params().name, {}};
    for (const auto& s : plant.axis(i).params().limit_switches)
      n.switches.push_back(s.name);
    out.push_back(std::move(n));
  }
  return out;
}

std::string fault_label(const FaultSpec& f) {
  std::string s = to_string(f.kind);
  if (!f.axis.empty()) s += ":" + f.axis;
  if (!f.limit_switch.empty()) s += ":" + f.limit_switch;
  return s;
}

}  // namespace

Emulator::Emulator(plant::RobotParams robot, EmulatorOptions options, FirmwareFactory firmware)
    : options_(std::move(options)),
      plant_(with_seed(std::move(robot), options_.seed)),
      hal_(plant_),
      link_(options_.link_capacity, plant::Rng::derive_seed(plant_.params().simulation.seed, 7)),
      flash_(options_.param_flash_bytes, options_.param_flash_file),
      app_slot_(options_.app_slot_file),
      fw_hal_{hal_, hal_, link_, flash_},
      factory_(std::move(firmware)),
      fault_active_(options_.faults.size(), false) {
  if (!factory_) throw std::invalid_argument("emulator: no firmware to run");
  check_fault_targets(options_.faults, axis_names(plant_), "faults");
  const double rate = plant_.params().simulation.servo_rate_hz;
  if (!(options_.log_rate_hz > 0.0) || options_.log_rate_hz > rate) {
    throw std::invalid_argument("emulator: log_rate_hz must be in (0, servo_rate_hz]");
  }
  log_every_ticks_ = static_cast<std::uint64_t>(std::llround(rate / options_.log_rate_hz));
  if (!options_.log_path.empty()) {
    log_.open(options_.log_path, plant_, rate / static_cast<double>(log_every_ticks_));
  }
  // The factory's image: only into a slot that was never programmed — no slot file yet, or
  // none kept. A kept slot that reads erased is an update interrupted after its erase: it must
  // leave the node in its bootloader, as it would the board.
  const auto erased = app_slot_.read(head_controller_updater_config().slot.address,
                                     head_controller_updater_config().slot.capacity);
  std::error_code ec;
  const bool never_programmed =
      options_.app_slot_file.empty() || !std::filesystem::exists(options_.app_slot_file, ec);
  if (!options_.blank_slot && never_programmed &&
      std::all_of(erased.begin(), erased.end(), [](std::uint8_t b) { return b == 0xFF; })) {
    boot::Updater factory(app_slot_, head_controller_updater_config());
    if (!program_image(factory, stand_in_image(options_.version))) {
      throw std::logic_error("emulator: the stand-in application image did not verify");
    }
  }
  schedule_boot();
  log_.write_row(plant_);
}

Emulator::~Emulator() {
  firmware_.reset();
  log_.flush();
}

void Emulator::boot() {
  ++power_ons_;
  const boot::Updater updater(app_slot_, head_controller_updater_config());
  const boot::SlotCheck slot = updater.check_slot();
  if (boot_request_ || !slot.valid()) {
    boot_request_ = false;
    headlink::Hello hello;
    hello.schema_hash = headlink::kSchemaHash;
    hello.firmware_major = options_.version.major;
    hello.firmware_minor = options_.version.minor;
    hello.firmware_patch = options_.version.patch;
    hello.board_id = static_cast<std::uint16_t>(head_controller_updater_config().slot.board);
    hello.node_id = options_.node_id;
    hello.capabilities = headlink::capability::kStream | headlink::capability::kBootloader;
    in_bootloader_ = true;
    firmware_ = std::make_unique<BootloaderFirmware>(fw_hal_, app_slot_, hello);
    log_.note_event(slot.valid() ? "boot:bootloader" : "boot:bootloader:no_valid_image");
    return;
  }
  in_bootloader_ = false;
  running_image_ = slot.header;
  BootedImage image;
  image.version = slot.header.version;
  image.name = slot.header.name;
  firmware_ = factory_(fw_hal_, image);
  log_.note_event("boot");
}

void Emulator::schedule_boot() {
  boot_at_us_ =
      plant_.time_us() + static_cast<std::uint64_t>(std::llround(options_.boot_time_s * 1e6));
  if (*boot_at_us_ == plant_.time_us()) {
    boot_at_us_.reset();
    boot();
  }
}

void Emulator::power_cycle() {
  firmware_.reset();
  hal_.outputs_off();
  link_.reset();
  boot_request_ = false;
  log_.note_event("reset");
  schedule_boot();
}

void Emulator::software_reset(bool into_bootloader) {
  firmware_.reset();
  hal_.outputs_off();
  boot_request_ = boot_request_ || into_bootloader;
  log_.note_event(into_bootloader ? "reset:into_bootloader" : "reset:software");
  schedule_boot();
}

void Emulator::set_fault(const FaultSpec& f, bool active) {
  std::optional<std::size_t> axis;
  if (!f.axis.empty()) axis = plant_.find_axis(f.axis);
  switch (f.kind) {
    case FaultKind::encoder_glitch:
      if (active) plant_.axis(*axis).encoder().inject_glitch(f.counts);
      break;
    case FaultKind::encoder_dead:
      plant_.axis(*axis).encoder().set_dead(active);
      break;
    case FaultKind::motor_jam:
      plant_.axis(*axis).set_jammed(active);
      break;
    case FaultKind::limit_stuck: {
      auto& a = plant_.axis(*axis);
      for (std::size_t s = 0; s < a.limit_switch_count(); ++s) {
        if (a.limit_switch(s).params().name != f.limit_switch) continue;
        a.limit_switch(s).set_fault(!active          ? plant::SwitchFault::none
                                    : f.stuck_active ? plant::SwitchFault::stuck_active
                                                     : plant::SwitchFault::stuck_inactive);
      }
      break;
    }
    case FaultKind::reset:
      if (active) power_cycle();
      break;
    default:
      break;  // link faults are summed in apply_faults
  }
  log_.note_event((active ? "start:" : "end:") + fault_label(f));
}

void Emulator::apply_faults(double t_s) {
  if (options_.faults.empty()) return;
  bool link_changed = false;
  for (std::size_t i = 0; i < options_.faults.size(); ++i) {
    const FaultSpec& f = options_.faults[i];
    const bool now = f.is_instant() ? t_s >= f.start_s : f.active_at(t_s);
    if (now == fault_active_[i]) continue;
    if (f.is_instant() && !now) continue;
    fault_active_[i] = now;
    link_changed = link_changed || f.is_link_fault();
    set_fault(f, now);
  }
  if (!link_changed) return;
  LinkConditions to_node, to_host;
  for (std::size_t i = 0; i < options_.faults.size(); ++i) {
    const FaultSpec& f = options_.faults[i];
    if (!fault_active_[i] || !f.is_link_fault()) continue;
    for (int d = 0; d < 2; ++d) {
      const bool host_to_node = d == 0;
      if (f.direction == LinkDirection::host_to_node && !host_to_node) continue;
      if (f.direction == LinkDirection::node_to_host && host_to_node) continue;
      LinkConditions& c = host_to_node ? to_node : to_host;
      // Independent faults of one kind combine as independent events.
      auto combine = [](double& p, double q) { p = 1.0 - (1.0 - p) * (1.0 - q); };
      switch (f.kind) {
        case FaultKind::frame_loss:
          combine(c.loss_probability, f.probability);
          break;
        case FaultKind::corruption:
          combine(c.corruption_probability, f.probability);
          c.corruption_bits = std::max(c.corruption_bits, f.bits);
          break;
        case FaultKind::delay:
          c.delay_s += f.delay_s;
          c.jitter_s += f.jitter_s;
          break;
        case FaultKind::duplication:
          combine(c.duplication_probability, f.probability);
          break;
        case FaultKind::reorder:
          combine(c.reorder_probability, f.probability);
          break;
        case FaultKind::bus_off:
          c.bus_off = true;
          break;
        case FaultKind::host_silence:
          if (host_to_node) c.silenced = true;
          break;
        default:
          break;
      }
    }
  }
  link_.set_conditions(to_node, to_host);
}

void Emulator::step() {
  const std::uint64_t t_us = plant_.time_us();
  apply_faults(static_cast<double>(plant_.time_ns()) * 1e-9);
  link_.set_time_us(t_us);
  if (!firmware_ && boot_at_us_ && t_us >= *boot_at_us_) {
    boot_at_us_.reset();
    boot();
  }
  if (firmware_) {
    firmware_->poll();
    const ResetRequest request = firmware_->reset_request();
    if (request != ResetRequest::none) {
      software_reset(request == ResetRequest::reset_into_bootloader);
    } else {
      firmware_->servo_tick();
    }
  }
  plant_.advance_tick();
  if (plant_.ticks() % log_every_ticks_ == 0) log_.write_row(plant_);
}

void Emulator::run_ticks(std::uint64_t ticks) {
  for (std::uint64_t k = 0; k < ticks; ++k)
    step();
}

void Emulator::run_for_s(double seconds) {
  const auto ticks = static_cast<std::uint64_t>(
      std::llround(seconds * 1e9 / static_cast<double>(plant_.tick_period_ns())));
  run_ticks(ticks);
}

void Emulator::run_realtime(double seconds, const std::atomic<bool>& stop,
                            const std::function<void()>& between) {
  using clock = std::chrono::steady_clock;
  // How far simulated time may lag the wall clock. An emulator that falls further behind (a
  // loaded machine, a transport whose writes wait for a reader) lets simulated time slip
  // rather than catch up later in a burst: a burst of simulated seconds in a few wall
  // milliseconds would starve the host's heartbeats in simulated time and trip the watchdog.
  constexpr std::uint64_t kMaxLagNs = 20'000'000;
  auto start_wall = clock::now();
  const std::uint64_t start_ns = plant_.time_ns();
  const std::uint64_t end_ns =
      seconds > 0.0 ? start_ns + static_cast<std::uint64_t>(std::llround(seconds * 1e9))
                    : UINT64_MAX;
  const auto running = [&] {
    return !stop.load(std::memory_order_relaxed) && plant_.time_ns() < end_ns;
  };
  while (running()) {
    auto wall_ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - start_wall).count());
    const std::uint64_t sim_ns = plant_.time_ns() - start_ns;
    if (wall_ns > sim_ns + kMaxLagNs) {
      const std::uint64_t slip_ns = wall_ns - sim_ns - kMaxLagNs;
      start_wall += std::chrono::nanoseconds(slip_ns);
      wall_ns -= slip_ns;
      realtime_slip_ns_ += slip_ns;
    }
    // Every tick whose time has come (at most kMaxLagNs of them), the stop request seen between
    // any two; then the wall clock gets half a millisecond.
    while (running() && plant_.time_ns() - start_ns <= wall_ns) {
      step();
      if (between) between();
    }
    log_.flush();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

}  // namespace vergence::emulator
