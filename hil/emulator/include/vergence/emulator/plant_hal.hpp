// The firmware core's servo HAL bound to the plant: what the STM32F405 board's timers, ADC and
// GPIO do with real motors, done with plant models.
//
//   encoder_counts[i]  the plant encoder's counter truncated to 16 bits (a timer in encoder mode)
//   gpio_in            limit switches (a switch that trips below its position is the axis'
//                      negative limit, one that trips above is the positive one), the encoder
//                      index, the emergency-stop input
//   pwm_duty, enables  duty = pwm_duty / kPwmDutyFullScale, bridge enable per axis
//
// The index pulse is one count wide, far shorter than a tick at speed, so the emulator stretches
// it (as a pulse-stretcher flip-flop on the board would): the bit is set for the tick after the
// mark passed. Axes of the firmware that the robot does not have read 0 and their outputs are
// ignored. Time is the plant's simulated clock.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "vergence/fw/hal.hpp"
#include "vergence/plant/plant.hpp"

namespace vergence::emulator {

// The plant axis name of each firmware axis (fw::AxisId order).
inline constexpr std::array<const char*, fw::kAxisCount> kAxisNames = {
    "pan", "elevation", "vergence_left", "vergence_right", "steering", "drive"};

class PlantHal final : public fw::Clock, public fw::ServoIo {
 public:
  explicit PlantHal(plant::Plant& plant);

  std::uint64_t now_us() const override { return plant_.time_us(); }
  void read_servo_inputs(fw::ServoInputs& in) override;
  void write_servo_outputs(const fw::ServoOutputs& out) override;

  // The plant axis behind a firmware axis, if the robot has it.
  std::optional<std::size_t> plant_axis(std::size_t fw_axis) const { return map_[fw_axis]; }

  void set_emergency_stop(bool active) { emergency_stop_ = active; }
  // A camera trigger edge at the present time (the board's edge interrupt).
  void trigger_camera();
  // All outputs off, as after a reset (the MCU's pins float, the bridges' enables pull down).
  void outputs_off();

  const fw::ServoOutputs& last_outputs() const { return last_outputs_; }
  std::uint64_t ticks_read() const { return ticks_read_; }

 private:
  plant::Plant& plant_;
  std::array<std::optional<std::size_t>, fw::kAxisCount> map_{};
  fw::ServoOutputs last_outputs_{};
  bool emergency_stop_ = false;
  std::uint32_t camera_edges_ = 0;
  std::uint64_t camera_time_us_ = 0;
  std::uint64_t ticks_read_ = 0;
};

}  // namespace vergence::emulator
