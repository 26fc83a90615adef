#include "vergence/plant/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vergence::plant {

Plant::Plant(const RobotParams& params) : params_(params) {
  const auto& sim = params_.simulation;
  if (!(sim.servo_rate_hz > 0.0) || !std::isfinite(sim.servo_rate_hz)) {
    throw std::invalid_argument("plant: servo_rate_hz must be > 0");
  }
  const double period_ns = 1e9 / sim.servo_rate_hz;
  tick_ns_ = static_cast<std::uint64_t>(std::llround(period_ns));
  if (tick_ns_ == 0 || std::abs(period_ns - static_cast<double>(tick_ns_)) > 1e-6) {
    throw std::invalid_argument(
        "plant: the servo period 1/servo_rate_hz must be a whole number of ns");
  }
  if (sim.substeps == 0) throw std::invalid_argument("plant: substeps must be >= 1");
  const double substep_s = static_cast<double>(tick_ns_) * 1e-9 / static_cast<double>(sim.substeps);
  axes_.reserve(params_.axes.size());
  for (std::size_t i = 0; i < params_.axes.size(); ++i) {
    axes_.emplace_back(params_.axes[i], substep_s, Rng::derive_seed(sim.seed, 100U + i));
  }
  if (params_.vehicle.enabled) {
    steering_axis_ = find_axis(params_.vehicle.steering_axis);
    drive_axis_ = find_axis(params_.vehicle.drive_axis);
    if (!steering_axis_ || !drive_axis_) {
      throw std::invalid_argument("plant: the vehicle's steering axis '" +
                                  params_.vehicle.steering_axis + "' and drive axis '" +
                                  params_.vehicle.drive_axis + "' must both be axes");
    }
    vehicle_.emplace(params_.vehicle, Rng::derive_seed(sim.seed, 1));
    last_drive_angle_rad_ = axes_[*drive_axis_].state().output_angle_rad;
  }
}

std::optional<std::size_t> Plant::find_axis(std::string_view name) const {
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].params().name == name) return i;
  }
  return std::nullopt;
}

void Plant::advance_tick() {
  const std::uint32_t substeps = params_.simulation.substeps;
  for (auto& axis : axes_)
    axis.advance(substeps);
  if (vehicle_) {
    const double drive = axes_[*drive_axis_].state().output_angle_rad;
    vehicle_->advance(axes_[*steering_axis_].state().output_angle_rad,
                      drive - last_drive_angle_rad_);
    last_drive_angle_rad_ = drive;
  }
  time_ns_ += tick_ns_;
  ++ticks_;
}

}  // namespace vergence::plant
