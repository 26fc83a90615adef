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

#include <unistd.h>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/record/stream_reader.hpp"
#include "vergence/robot/headlink_frames.hpp"
#include "vergence/robot/port_log.hpp"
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

// Where the recorded run goes (and the replay reads it from).
std::filesystem::path recording_file() {
  return std::filesystem::temp_directory_path() /
         ("vergence-bench-run-" + std::to_string(::getpid()) + ".mcap");
}

vergence::scenario::CheckedScenario checked_scenario(const std::string& name) {
  const std::string config = VERGENCE_SOURCE_DIR "/config";
  return vergence::scenario::load_checked_scenario(
      vergence::scenario::resolve_scenario(name, config));
}

app::PipelineInputs inputs_of(const vergence::scenario::CheckedScenario& checked) {
  app::PipelineInputs in;
  in.scenario = checked.scenario;
  in.plan = checked.plan;
  in.head = vergence::vision::load_head_model(checked.scenario.head_geometry.string());
  in.seed = 1;
  return in;
}

RunSummary summary_of(const vergence::report::RunRecord& record) {
  return {record.sim_time_s, static_cast<double>(record.measurements),
          static_cast<double>(record.features_initialised),
          static_cast<double>(record.fixation_switches)};
}

// One simulated run of a scenario as `vergence run --scenario NAME --seed 1 --quiet` does it;
// `record` as `vergence run` records it (a queued Recorder), or with --no-record.
RunSummary run_scenario(const std::string& name, bool record = false) {
  const vergence::scenario::CheckedScenario checked = checked_scenario(name);
  app::PipelineInputs in = inputs_of(checked);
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
  std::shared_ptr<vergence::record::Recorder> recorder;
  if (record) recorder = std::make_shared<vergence::record::Recorder>(recording_file());
  // Recorded as `vergence run` records it: the queued recorder and the link's frames.
  std::optional<vergence::robot::HeadlinkFrameTap> frames;
  return summary_of(app::run_pipeline(
      robot, in,
      [&](vergence::topics::Bus& bus) {
        if (!recorder) return;
        bus.attach_queued(recorder, 4096);
        frames.emplace(robot.channel(), bus, [&robot](const vergence::transport::WireFrame&) {
          return vergence::topics::Time::from_seconds(robot.now_s());
        });
      },
      [&frames] { frames.reset(); }));
}

// `vergence replay` of that recording: the file read into the robot's log, and the pipeline
// run on it (the scenario's landmarks from its world file, as the replay command has them).
RunSummary replay_recording(const std::string& name) {
  const vergence::scenario::CheckedScenario checked = checked_scenario(name);
  app::PipelineInputs in = inputs_of(checked);
  in.landmarks = checked.landmarks;
  vergence::robot::PortLog log;
  const vergence::record::Reader reader{recording_file()};
  (void)vergence::record::read_stream(reader, {},
                                      [&log](const vergence::topics::Message& m) { log.add(m); });
  vergence::robot::ReplayRobot robot{std::move(log)};
  return summary_of(app::run_pipeline(robot, in));
}

template <class Run>
void measure(benchmark::State& state, Run&& run) {
  double sim_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  RunSummary last;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_s();
    last = run();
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

void BM_CorridorRoundTrip(benchmark::State& state) {
  measure(state, [] { return run_scenario("corridor-round-trip"); });
}
BENCHMARK(BM_CorridorRoundTrip)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// The same run recorded (issue 18: recording may cost at most 10 % of the wall time; compare
// real_time_factor with BM_CorridorRoundTrip's of the same run of this binary).
void BM_CorridorRoundTripRecorded(benchmark::State& state) {
  measure(state, [] { return run_scenario("corridor-round-trip", true); });
  std::error_code ec;
  state.counters["recording_mib"] =
      static_cast<double>(std::filesystem::file_size(recording_file(), ec)) / (1024.0 * 1024.0);
}
BENCHMARK(BM_CorridorRoundTripRecorded)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// Its replay from the file (issue 18: at least 5x real time), reading the file included.
void BM_CorridorRoundTripReplay(benchmark::State& state) {
  measure(state, [] { return replay_recording("corridor-round-trip"); });
  std::filesystem::remove(recording_file());
}
BENCHMARK(BM_CorridorRoundTripReplay)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();
