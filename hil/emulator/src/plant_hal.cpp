#include "vergence/emulator/plant_hal.hpp"

namespace vergence::emulator {

PlantHal::PlantHal(plant::Plant& plant) : plant_(plant) {
  for (std::size_t i = 0; i < fw::kAxisCount; ++i)
    map_[i] = plant_.find_axis(kAxisNames[i]);
}

void PlantHal::read_servo_inputs(fw::ServoInputs& in) {
  in.now_us = plant_.time_us();
  in.gpio_in = emergency_stop_ ? fw::gpio_in::emergency_stop : 0U;
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    in.encoder_counts[i] = 0;
    if (!map_[i]) continue;
    plant::Axis& axis = plant_.axis(*map_[i]);
    // A 16-bit timer counter holds the low bits of the count (two's complement wrap).
    in.encoder_counts[i] =
        static_cast<std::uint16_t>(static_cast<std::uint64_t>(axis.encoder_count()) & 0xFFFFU);
    for (std::size_t s = 0; s < axis.limit_switch_count(); ++s) {
      if (!axis.limit_active(s)) continue;
      const bool negative = axis.limit_switch(s).params().side == plant::LimitSide::below;
      in.gpio_in |= negative ? fw::gpio_in::limit_negative(i) : fw::gpio_in::limit_positive(i);
    }
    if (axis.encoder().index_latched()) {
      in.gpio_in |= fw::gpio_in::index_pulse(i);
      axis.encoder().clear_index();
    }
  }
  in.camera_trigger_edges = camera_edges_;
  in.camera_trigger_time_us = camera_time_us_;
  ++ticks_read_;
}

void PlantHal::write_servo_outputs(const fw::ServoOutputs& out) {
  last_outputs_ = out;
  for (std::size_t i = 0; i < fw::kAxisCount; ++i) {
    if (!map_[i]) continue;
    plant::Axis& axis = plant_.axis(*map_[i]);
    axis.set_bridge_enabled((out.gpio_out & fw::gpio_out::axis_enable(i)) != 0U);
    axis.set_duty(static_cast<double>(out.pwm_duty[i]) /
                  static_cast<double>(fw::kPwmDutyFullScale));
  }
}

void PlantHal::trigger_camera() {
  ++camera_edges_;
  camera_time_us_ = plant_.time_us();
}

void PlantHal::outputs_off() {
  last_outputs_ = {};
  for (std::size_t i = 0; i < plant_.axis_count(); ++i)
    plant_.axis(i).controller_power_cycle();
}

}  // namespace vergence::emulator
