// Cost of one servo tick with six axes and trajectories running (host CPU). The Cortex-M4
// instruction count of the same tick is measured in QEMU by the board's PIL test.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>

#include "vergence/fw/controller.hpp"
#include "vergence/fw/trajectory.hpp"

namespace {

using namespace vergence::fw;

// A perfect plant: every encoder reads the axis' reference position (so the loops run with
// small errors and no fault trips), the camera triggers at 30 Hz.
class BenchHal final : public Clock, public ServoIo, public Transport, public ParamFlash {
 public:
  const Controller* controller = nullptr;
  std::uint64_t now = 0;
  std::uint32_t edges = 0;

  std::uint64_t now_us() const override { return now / 10; }
  void read_servo_inputs(ServoInputs& in) override {
    now += 1;  // 0.1 µs units: 10 kHz
    in.now_us = now / 10;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      const std::int64_t p = controller->axis(static_cast<AxisId>(i)).reference().position_q32();
      in.encoder_counts[i] = static_cast<std::uint16_t>(p >> 32);
    }
    if (now % 333 == 0) ++edges;
    in.camera_trigger_edges = edges;
    in.camera_trigger_time_us = in.now_us;
    in.gpio_in = 0;
  }
  void write_servo_outputs(const ServoOutputs& out) override { benchmark::DoNotOptimize(out); }
  bool receive(ReceivedMessage&) override { return false; }
  bool send(std::uint16_t, std::span<const std::uint8_t>) override { return true; }
  std::size_t size_bytes() const override { return 0; }
  bool read(std::size_t, std::span<std::uint8_t>) override { return false; }
  bool erase() override { return false; }
  bool write(std::size_t, std::span<const std::uint8_t>) override { return false; }
};

void BM_ServoTick6Axes(benchmark::State& state) {
  BenchHal io;
  Hal hal{io, io, io, io};
  Controller c(hal);
  io.controller = &c;
  c.start(ControllerConfig{});
  c.request_all(AxisRequest::enable);
  c.tick();
  bool out = true;
  auto command = [&] {
    out = !out;
    const double s = out ? 1.0 : -1.0;
    const std::array<SaccadeTarget, 4> head{{{AxisId::pan, 0.8 * s},
                                             {AxisId::elevation, -0.4 * s},
                                             {AxisId::vergence_left, out ? 0.3 : 0.05},
                                             {AxisId::vergence_right, out ? 0.35 : 0.02}}};
    c.saccade(head);
    c.move_to(AxisId::steering, 0.4 * s);
    c.set_velocity(AxisId::drive, 10.0 * s);
    c.heartbeat();
  };
  command();
  std::int64_t ticks = 0;
  for (auto _ : state) {
    c.tick();
    if (++ticks % 4000 == 0) {  // a new saccade every 0.4 s, always mid-move or just arrived
      state.PauseTiming();
      command();
      state.ResumeTiming();
    }
  }
  if (c.status().faults != 0) state.SkipWithError("an axis faulted during the benchmark");
  state.counters["ticks"] = static_cast<double>(ticks);
  state.counters["tick_ns"] = benchmark::Counter(
      static_cast<double>(ticks), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ServoTick6Axes);

// The host's cost of predicting one saccade's duration (active-vision selection).
void BM_SaccadeDuration4Axes(benchmark::State& state) {
  const std::array<double, 4> start{0.0, 0.1, 0.05, 0.05};
  std::array<double, 4> target{0.5, -0.2, 0.1, 0.12};
  const std::array<MotionLimits, 4> limits{
      {{8.0, 150.0}, {6.0, 120.0}, {10.0, 200.0}, {10.0, 200.0}}};
  for (auto _ : state) {
    target[0] += 1e-6;
    benchmark::DoNotOptimize(saccade_duration_s(start, target, limits));
  }
}
BENCHMARK(BM_SaccadeDuration4Axes);

}  // namespace

BENCHMARK_MAIN();
