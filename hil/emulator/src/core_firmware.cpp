#include "vergence/emulator/core_firmware.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "vergence/emulator/plant_hal.hpp"

namespace vergence::emulator {

namespace {

// Soft limits this far inside the limit switches, so that normal motion never trips them.
constexpr double kSwitchMarginRad = 0.02;

}  // namespace

fw::ControllerConfig controller_config_for(const plant::RobotParams& robot) {
  fw::ControllerConfig config;
  config.servo_hz = robot.simulation.servo_rate_hz;
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    fw::AxisConfig& a = config.axes[i];
    const plant::AxisParams* p = nullptr;
    for (const auto& candidate : robot.axes) {
      if (candidate.name == kAxisNames[i]) p = &candidate;
    }
    if (p == nullptr) {
      a.fitted = false;
      continue;
    }
    a.fitted = true;
    a.counts_per_rev = static_cast<double>(p->encoder.counts_per_rev);
    a.gear_ratio = p->encoder.mount == plant::EncoderMount::motor ? p->gearbox.ratio : 1.0;
    a.direction = 1;
    for (const auto& s : p->limit_switches) {
      if (s.side == plant::LimitSide::below) {
        a.soft_min_rad = std::max(a.soft_min_rad, s.position_rad + kSwitchMarginRad);
      } else {
        a.soft_max_rad = std::min(a.soft_max_rad, s.position_rad - kSwitchMarginRad);
      }
    }
    // Feed-forward from the motor model, as commissioning would identify it: the duty that
    // holds a speed against back-EMF and viscous friction, and the duty that gives an
    // acceleration to the reflected inertia (both per output-side unit).
    const double n = p->gearbox.ratio;
    const double reflect = 1.0 / (p->gearbox.efficiency * n * n);
    const double r = p->motor.resistance_ohm + p->bridge.on_resistance_ohm;
    const double kt = p->motor.torque_constant_nm_per_a;
    const double viscous = p->motor.viscous_nm_s_per_rad + p->load.viscous_nm_s_per_rad * reflect;
    const double inertia = p->motor.rotor_inertia_kg_m2 + p->load.inertia_kg_m2 * reflect;
    a.velocity_ff = (p->motor.back_emf_v_s_per_rad + r * viscous / kt) * n / p->bridge.supply_v;
    a.accel_ff = r * inertia * n / (kt * p->bridge.supply_v);
    // Decelerations the drive can really deliver: at most half of what the stalled motor's
    // torque gives the reflected inertia at the effort limit (the other half is the margin for
    // back-EMF and friction). The firmware's defaults suit a light head axis; a heavy vehicle
    // cannot stop at them.
    const double stall_torque_out =
        p->gearbox.efficiency * n * kt * (p->bridge.supply_v * a.effort_limit) / r;
    const double accel_capability = stall_torque_out / (inertia * n * n * p->gearbox.efficiency);
    a.quick_stop_decel_rad_s2 = std::min(a.quick_stop_decel_rad_s2, 0.5 * accel_capability);
    a.max_accel_rad_s2 = std::min(a.max_accel_rad_s2, 0.5 * accel_capability);
    if (p->hard_stop.enabled) {
      a.soft_min_rad = std::max(a.soft_min_rad, p->hard_stop.min_rad + kSwitchMarginRad);
      a.soft_max_rad = std::min(a.soft_max_rad, p->hard_stop.max_rad - kSwitchMarginRad);
    }
  }
  if (robot.vehicle.enabled) {
    config.odometry.wheelbase_m = robot.vehicle.wheelbase_m;
    config.odometry.wheel_radius_m = robot.vehicle.wheel_radius_m;
    const auto& steer = config.axes[fw::axis_index(fw::AxisId::steering)];
    config.odometry.max_steering_rad =
        std::min(config.odometry.max_steering_rad,
                 std::max(std::abs(steer.soft_min_rad), std::abs(steer.soft_max_rad)));
  }
  return config;
}

CoreFirmware::CoreFirmware(fw::Hal& hal, const fw::ControllerConfig& defaults,
                           const fw::NodeIdentity& identity)
    : hal_(hal),
      config_(defaults),
      controller_(hal_),
      dispatcher_(controller_, hal_, config_, this) {
  param_load_ = fw::load_params(hal_.flash, config_);
  boot_counter_ = param_load_.boot_counter + 1;
  // A store that failed its checks is left as it is (for inspection), as the board does; the
  // boot counter then restarts from 1 and the fault tells the host.
  if (!param_load_.fault()) fw::save_params(hal_.flash, config_, boot_counter_);
  controller_.start(config_, param_load_.fault() ? fw::fault::parameter_store_corrupt : 0U);
  dispatcher_.begin(identity, boot_counter_);
}

bool CoreFirmware::enter_bootloader() {
  if (!bootloader_requested_) bootloader_at_us_ = hal_.clock.now_us() + kBootEnterDelayUs;
  bootloader_requested_ = true;
  return true;
}

void CoreFirmware::poll() {
  dispatcher_.poll();
  if (bootloader_requested_ && hal_.clock.now_us() >= bootloader_at_us_) {
    reset_ = ResetRequest::reset_into_bootloader;
  }
}

FirmwareFactory core_firmware(fw::ControllerConfig config, CoreFirmware** last,
                              fw::NodeIdentity identity) {
  return [config, last, identity](fw::Hal& hal,
                                  const BootedImage& image) -> std::unique_ptr<Firmware> {
    fw::NodeIdentity id = identity;
    id.firmware_major = image.version.major;
    id.firmware_minor = image.version.minor;
    id.firmware_patch = image.version.patch;
    id.capabilities |= headlink::capability::kBootloader;
    auto fw = std::make_unique<CoreFirmware>(hal, config, id);
    if (last != nullptr) *last = fw.get();
    return fw;
  };
}

}  // namespace vergence::emulator
