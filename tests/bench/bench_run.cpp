// The whole of `vergence run --scenario corridor-round-trip` (issue 17, "Numbers"): the scenario
// loaded and checked, the simulated robot booted, handshaken and homed (the firmware core and
// the plant in lockstep, headlink over the stream framing, the renderer as the cameras), and the
// active-SLAM pipeline to the end of its plan — the library entry points that cmd_run.cpp calls,
// without the outputs. One iteration is one run of about 150 simulated seconds.
//   real_time_factor     = simulated seconds / wall seconds of the run (goal: at least 10);
//   real_time_factor_cpu = simulated seconds / CPU seconds of the process, i.e. what the run
//                          would give on an idle machine: the build machines are shared, and
//                          under contention the wall clock measures the other jobs too;
//   sim_time_s, measurements, features, fixation_switches: what was run, so that a faster run
//                          that does something else shows (the estimates themselves are
//                          compared bit for bit by the system tests, not here).
// Measured, never asserted.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <string>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/sim/sim_robot.hpp"
#include "vergence/sim/world_files.hpp"
#include "vergence/vision/head.hpp"

namespace {

namespace app = vergence::app;

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// What one run did, from its record (whose type and home change as the outputs move on).
struct RunSummary {
  double sim_time_s = 0.0;
  double measurements = 0.0;
  double features = 0.0;
  double fixation_switches = 0.0;
};

// One simulated run of a scenario as `vergence run --scenario NAME --seed 1 --quiet` does it.
RunSummary run_scenario(const std::string& name) {
  const std::string config = VERGENCE_SOURCE_DIR "/config";
  vergence::scenario::CheckedScenario checked =
      vergence::scenario::load_checked_scenario(vergence::scenario::resolve_scenario(name, config));
  app::PipelineInputs in;
  in.scenario = checked.scenario;
  in.plan = checked.plan;
  in.head = vergence::vision::load_head_model(checked.scenario.head_geometry.string());
  in.seed = 1;
  vergence::sim::SimRobotOptions so;
  so.robot_file = checked.scenario.robot;
  so.head_geometry_file = checked.scenario.head_geometry;
  so.world_file = checked.scenario.world;
  so.seed = in.seed;
  so.slip_scale = checked.scenario.slip_scale;
  vergence::sim::SimRobot robot{so};
  if (checked.scenario.set_head_limits)
    robot.set_head_limits(checked.scenario.head_max_velocity_rad_s,
                          checked.scenario.head_max_accel_rad_s2);
  in.landmarks = vergence::sim::scene_landmarks(robot.scene());
  const auto record = app::run_pipeline(robot, in);
  return {record.sim_time_s, static_cast<double>(record.measurements),
          static_cast<double>(record.features_initialised),
          static_cast<double>(record.fixation_switches)};
}

void BM_CorridorRoundTrip(benchmark::State& state) {
  double sim_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  RunSummary last;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_s();
    last = run_scenario("corridor-round-trip");
    cpu_s += process_cpu_s() - cpu_start;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wall_s += wall;
    sim_s += last.sim_time_s;
    state.SetIterationTime(wall);
  }
  state.counters["real_time_factor"] = wall_s > 0.0 ? sim_s / wall_s : 0.0;
  state.counters["real_time_factor_cpu"] = cpu_s > 0.0 ? sim_s / cpu_s : 0.0;
  state.counters["sim_time_s"] = last.sim_time_s;
  state.counters["measurements"] = last.measurements;
  state.counters["features"] = last.features;
  state.counters["fixation_switches"] = last.fixation_switches;
}
BENCHMARK(BM_CorridorRoundTrip)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();
