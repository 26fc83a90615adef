// A controller on the simulated HAL, stepped in lockstep, with the host's heartbeat.
#pragma once

#include <functional>

#include "sim_hal.hpp"

namespace vergence::fw::test {

struct Rig {
  SimHal sim;
  Hal hal = sim.hal();
  Controller c{hal};
  ControllerConfig cfg = sim_config();
  bool send_heartbeats = true;

  void start(std::uint32_t faults = 0) {
    sim.servo_hz = cfg.servo_hz;
    configure_sim_motors(sim, cfg);
    c.start(cfg, faults);
  }
  /// Runs for `seconds`, sending a heartbeat every 10 ms and servicing the main loop every
  /// millisecond; `each_tick` (optional) runs after every tick.
  void run(double seconds, const std::function<void()>& each_tick = {}) {
    const int ticks = static_cast<int>(std::lround(seconds * cfg.servo_hz));
    const int per_ms = static_cast<int>(cfg.servo_hz / 1000.0);
    for (int k = 0; k < ticks; ++k) {
      c.tick();
      sim.advance_plant();
      if (each_tick) each_tick();
      if (k % per_ms == 0) c.service();
      if (send_heartbeats && k % (10 * per_ms) == 0) c.heartbeat();
    }
  }
  AxisStatus axis(AxisId a) const { return c.status().axes[axis_index(a)]; }
  /// Enables every fitted axis and lets the request be taken.
  void enable_all() {
    EXPECT_EQ(c.request_all(AxisRequest::enable), CommandResult::ok);
    run(0.001);
  }
};

}  // namespace vergence::fw::test
