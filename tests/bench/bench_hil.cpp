// Real-time factor of the HIL emulator: the firmware core servoing all six axes of the default
// robot at its 10 kHz tick, with the plant's substeps (4 per tick), in simulated time. Every axis
// is enabled and moving (the head in repeated saccades, the steering swinging, the drive wheel
// turning), the heartbeat arrives every 10 ms, no ground-truth log is written.
//   real_time_factor      = simulated seconds / CPU seconds of the emulating thread, i.e. what one
//                           core delivers (goal: ≥ 50). The CPU time is used because the build
//                           machines are shared: under contention the wall clock measures the
//                           other jobs as much as the emulator.
//   real_time_factor_wall = simulated seconds / wall seconds, for comparison.
// BM_PlantOnly measures the plant alone (six axes, substeps) for comparison.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <ctime>

#include "vergence/emulator/core_firmware.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/plant/config.hpp"

namespace {

using namespace vergence;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

plant::RobotParams robot() {
  plant::RobotParams r =
      plant::load_robot_config(plant::default_robot_config_path(VERGENCE_SOURCE_DIR));
  for (auto& a : r.axes)
    a.initial_position_rad = 0.0;
  return r;
}

void BM_EmulatorRealTimeFactor(benchmark::State& state) {
  const plant::RobotParams params = robot();
  const fw::ControllerConfig config = emulator::controller_config_for(params);
  emulator::CoreFirmware* firmware = nullptr;
  emulator::Emulator emu(params, {}, emulator::core_firmware(config, &firmware));
  fw::Controller& c = firmware->controller();
  c.request_all(fw::AxisRequest::enable);
  emu.run_ticks(20);
  c.set_velocity(fw::AxisId::drive, 10.0);
  double sign = 1.0;
  std::uint64_t ticks = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = thread_cpu_s();
    // One simulated second per iteration: a saccade every 100 ms, steering swings every 500 ms.
    for (int k = 0; k < 10000; ++k) {
      if (emu.ticks() % 100 == 0) c.heartbeat();
      if (emu.ticks() % 1000 == 0) {
        sign = -sign;
        const std::array<fw::SaccadeTarget, 4> t = {
            {{fw::AxisId::pan, 0.3 * sign},
             {fw::AxisId::elevation, -0.2 * sign},
             {fw::AxisId::vergence_left, 0.1 + 0.05 * sign},
             {fw::AxisId::vergence_right, 0.1 - 0.05 * sign}}};
        c.saccade(t);
      }
      if (emu.ticks() % 5000 == 0) c.move_to(fw::AxisId::steering, 0.2 * sign);
      emu.step();
    }
    ticks += 10000;
    cpu_s += thread_cpu_s() - cpu_start;
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double sim_s = static_cast<double>(ticks) / config.servo_hz;
  state.counters["real_time_factor"] = sim_s / cpu_s;
  state.counters["real_time_factor_wall"] = sim_s / wall_s;
  state.counters["faults"] = static_cast<double>(c.status().faults);
}
BENCHMARK(BM_EmulatorRealTimeFactor)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_PlantOnly(benchmark::State& state) {
  plant::Plant p(robot());
  for (std::size_t i = 0; i < p.axis_count(); ++i) {
    p.axis(i).set_bridge_enabled(true);
    p.axis(i).set_duty(0.05);
  }
  std::uint64_t ticks = 0;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_s();
    for (int k = 0; k < 10000; ++k)
      p.advance_tick();
    cpu_s += thread_cpu_s() - cpu_start;
    ticks += 10000;
  }
  state.counters["real_time_factor"] =
      static_cast<double>(ticks) / p.params().simulation.servo_rate_hz / cpu_s;
}
BENCHMARK(BM_PlantOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
