// The whole robot as physics: every axis of the head and the base, and the vehicle they move,
// advanced in lockstep with the firmware's servo tick (one advance_tick() per tick, each made of
// `substeps` integration steps). Time is simulated and kept in nanoseconds, so it is exact.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "vergence/plant/axis.hpp"
#include "vergence/plant/params.hpp"
#include "vergence/plant/vehicle.hpp"

namespace vergence::plant {

class Plant {
 public:
  // Throws std::invalid_argument when the parameters cannot describe a plant (the config
  // loader has already checked them key by key; this is the last line of defence).
  explicit Plant(const RobotParams& params);

  void advance_tick();

  std::uint64_t time_ns() const { return time_ns_; }
  std::uint64_t time_us() const { return time_ns_ / 1000U; }
  std::uint64_t tick_period_ns() const { return tick_ns_; }
  std::uint64_t ticks() const { return ticks_; }

  std::size_t axis_count() const { return axes_.size(); }
  Axis& axis(std::size_t index) { return axes_.at(index); }
  const Axis& axis(std::size_t index) const { return axes_.at(index); }
  std::optional<std::size_t> find_axis(std::string_view name) const;

  bool has_vehicle() const { return vehicle_.has_value(); }
  const Vehicle& vehicle() const { return vehicle_.value(); }

  const RobotParams& params() const { return params_; }

 private:
  RobotParams params_;
  std::vector<Axis> axes_;
  std::optional<Vehicle> vehicle_;
  std::optional<std::size_t> steering_axis_;
  std::optional<std::size_t> drive_axis_;
  double last_drive_angle_rad_ = 0.0;
  std::uint64_t tick_ns_ = 0;
  std::uint64_t time_ns_ = 0;
  std::uint64_t ticks_ = 0;
};

}  // namespace vergence::plant
