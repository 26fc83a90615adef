// A HAL for host tests: six brushed DC motors (the simple model of the closed-loop tests; the
// full plant comes with hil/plant), 16-bit encoders, limit switches, index pulses, a camera
// trigger, a RAM parameter sector and a message queue. Deterministic.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <limits>
#include <vector>

#include "vergence/fw/controller.hpp"
#include "vergence/fw/hal.hpp"

namespace vergence::fw::test {

/// DC motor with gearbox, motor side: J·ω' = Kt·i - b·ω - τ_load, i = (V·duty - Ke·ω)/R
/// (inductance neglected: the electrical time constant is far below the servo period).
struct DcMotor {
  double inertia_kg_m2 = 1e-6;    // rotor + reflected load
  double torque_constant = 0.02;  // N·m/A = V·s/rad
  double resistance_ohm = 1.0;
  double supply_v = 24.0;
  double viscous = 1e-6;           // N·m·s/rad
  double gear_ratio = 20.0;        // motor rev per joint rev
  double counts_per_rev = 8192.0;  // encoder on the motor
  int direction = 1;               // joint = motor angle / gear · direction (duty > 0 counts up)
  bool jammed = false;             // joint held still (a hard obstacle)
  double load_torque = 0.0;        // constant external torque at the motor, N·m

  double motor_angle = 0.0;  // rad
  double motor_speed = 0.0;  // rad/s

  void step(double duty, double dt) {
    if (jammed) {
      motor_speed = 0.0;
      return;
    }
    const double current = (supply_v * duty - torque_constant * motor_speed) / resistance_ohm;
    const double accel =
        (torque_constant * current - viscous * motor_speed - load_torque) / inertia_kg_m2;
    motor_speed += accel * dt;
    motor_angle += motor_speed * dt;
  }
  double joint_rad() const { return motor_angle / gear_ratio * direction; }
  std::uint16_t encoder() const {
    const double counts = std::floor(motor_angle / (2.0 * M_PI) * counts_per_rev);
    return static_cast<std::uint16_t>(static_cast<std::int64_t>(counts) & 0xffff);
  }
};

class SimHal final : public Clock, public ServoIo, public Transport, public ParamFlash {
 public:
  static constexpr int kSubsteps = 10;

  std::array<DcMotor, kAxisCount> motors{};
  double servo_hz = 10000.0;
  std::uint64_t time_us_x1000 = 0;  // nanoseconds, so 10 kHz periods stay exact
  std::uint32_t gpio_in = 0;
  // Optional switch positions (joint rad); NaN = none.
  std::array<double, kAxisCount> limit_negative_rad{};
  std::array<double, kAxisCount> limit_positive_rad{};
  std::array<double, kAxisCount> index_at_rad{};          // index pulse when |joint - this| small
  std::array<std::int32_t, kAxisCount> encoder_glitch{};  // added to the raw counter
  std::uint32_t trigger_edges = 0;
  std::uint64_t trigger_time_us = 0;
  ServoOutputs last_out{};
  std::vector<std::uint8_t> flash = std::vector<std::uint8_t>(4096, 0xff);
  struct Sent {
    std::uint16_t id;
    std::vector<std::uint8_t> payload;
  };
  std::vector<Sent> sent;
  struct Incoming {
    std::uint16_t id;
    std::vector<std::uint8_t> payload;
  };
  std::deque<Incoming> incoming;
  std::vector<std::uint8_t> rx_buffer;
  bool flash_fail = false;

  SimHal() {
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      limit_negative_rad[i] = std::numeric_limits<double>::quiet_NaN();
      limit_positive_rad[i] = std::numeric_limits<double>::quiet_NaN();
      index_at_rad[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }

  Hal hal() { return Hal{*this, *this, *this, *this}; }
  std::uint64_t now_ns() const { return time_us_x1000; }

  // Clock
  std::uint64_t now_us() const override { return time_us_x1000 / 1000; }

  // ServoIo
  void read_servo_inputs(ServoInputs& in) override {
    in.now_us = now_us();
    std::uint32_t g = gpio_in;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      in.encoder_counts[i] = static_cast<std::uint16_t>(motors[i].encoder() + encoder_glitch[i]);
      const double q = motors[i].joint_rad();
      if (!std::isnan(limit_negative_rad[i]) && q <= limit_negative_rad[i]) {
        g |= gpio_in::limit_negative(i);
      }
      if (!std::isnan(limit_positive_rad[i]) && q >= limit_positive_rad[i]) {
        g |= gpio_in::limit_positive(i);
      }
      if (!std::isnan(index_at_rad[i]) && std::fabs(q - index_at_rad[i]) < 2e-4) {
        g |= gpio_in::index_pulse(i);
      }
    }
    in.gpio_in = g;
    in.camera_trigger_edges = trigger_edges;
    in.camera_trigger_time_us = trigger_time_us;
  }
  void write_servo_outputs(const ServoOutputs& out) override { last_out = out; }

  /// Advances the plant by one servo period with the last outputs applied.
  void advance_plant() {
    const double dt = 1.0 / servo_hz / kSubsteps;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      const bool enabled = (last_out.gpio_out & gpio_out::axis_enable(i)) != 0;
      const double duty = enabled ? last_out.pwm_duty[i] / 32767.0 : 0.0;
      for (int s = 0; s < kSubsteps; ++s)
        motors[i].step(duty, dt);
    }
    time_us_x1000 += static_cast<std::uint64_t>(std::llround(1e9 / servo_hz));
  }

  // Transport
  bool receive(ReceivedMessage& out) override {
    if (incoming.empty()) return false;
    rx_buffer = incoming.front().payload;
    out.message_id = incoming.front().id;
    out.payload = std::span<const std::uint8_t>(rx_buffer.data(), rx_buffer.size());
    out.source_node = 0;
    out.received_us = now_us();
    incoming.pop_front();
    return true;
  }
  bool send(std::uint16_t id, std::span<const std::uint8_t> payload) override {
    sent.push_back({id, std::vector<std::uint8_t>(payload.begin(), payload.end())});
    return true;
  }

  // ParamFlash
  std::size_t size_bytes() const override { return flash.size(); }
  bool read(std::size_t offset, std::span<std::uint8_t> out) override {
    if (offset > flash.size() || out.size() > flash.size() - offset) return false;
    std::memcpy(out.data(), flash.data() + offset, out.size());
    return true;
  }
  bool erase() override {
    if (flash_fail) return false;
    std::fill(flash.begin(), flash.end(), 0xff);
    return true;
  }
  bool write(std::size_t offset, std::span<const std::uint8_t> data) override {
    if (flash_fail || offset > flash.size() || data.size() > flash.size() - offset) return false;
    for (std::size_t k = 0; k < data.size(); ++k)
      flash[offset + k] &= data[k];
    return true;
  }
};

/// Runs controller ticks in lockstep with the plant.
inline void run_ticks(Controller& c, SimHal& sim, int ticks) {
  for (int k = 0; k < ticks; ++k) {
    c.tick();
    sim.advance_plant();
  }
}

/// A configuration tuned for SimHal's default motor.
inline ControllerConfig sim_config() {
  ControllerConfig cfg;
  for (auto& a : cfg.axes) {
    a.velocity_ff = 1.0 / 60.0;  // back-EMF: 60 rad/s joint speed per unit duty
    a.position_kp = 100.0;
    a.velocity_kp = 0.08;
    a.velocity_ki = 4.0;
  }
  // The steering motor has a 50:1 gear.
  cfg.axes[4].velocity_ff = 50.0 / 1200.0;
  return cfg;
}

inline void configure_sim_motors(SimHal& sim, const ControllerConfig& cfg) {
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    sim.motors[i].gear_ratio = cfg.axes[i].gear_ratio;
    sim.motors[i].counts_per_rev = cfg.axes[i].counts_per_rev;
    sim.motors[i].direction = cfg.axes[i].direction;
  }
}

}  // namespace vergence::fw::test
