// The whole of `vergence run --scenario corridor-round-trip` (issue 17, "Numbers"): the scenario
// loaded and checked, the simulated robot booted, handshaken and homed (the firmware core and
// the plant in lockstep, headlink over the stream framing, the renderer as the cameras), and the
// active-SLAM pipeline to the end of its plan — the library entry points that cmd_run.cpp calls,
// without the outputs. One iteration is one run of about 150 simulated seconds.
//   real_time_factor     = simulated seconds / wall seconds of the run (goal: at least 10);
//   real_time_factor_cpu = simulated seconds / CPU seconds of the process, i.e. what the run
//                          would give on an idle machine: the build machines are shared, and
//                          under contention the wall clock measures the other jobs too;
//   real_time_factor_thread = simulated seconds / CPU seconds of the run's own thread (the
//                          pipeline and the simulated robot in lockstep), without the sinks'
//                          threads: what the robot's loop itself costs;
//   sim_time_s, measurements, features, fixation_switches: what was run, so that a faster run
//                          that does something else shows (the estimates themselves are
//                          compared bit for bit by the system tests, not here).
// Measured, never asserted.
#include <benchmark/benchmark.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/live/live_sink.hpp"
#include "vergence/live/server.hpp"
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

double cpu_s(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
double process_cpu_s() {
  return cpu_s(CLOCK_PROCESS_CPUTIME_ID);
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

// Clients of a live view we did not write, each a node process (tests/js): `readers` that
// subscribe to every channel and decode every message (live_client.mjs), and `stalled` that
// subscribe to every channel and then read nothing (live_abuse.mjs stall). Ended (SIGTERM) when
// destroyed.
class LiveClients {
 public:
  LiveClients(std::uint16_t port, int readers, int stalled) {
    const std::string js = VERGENCE_SOURCE_DIR "/tests/js/";
    const std::string url = "ws://127.0.0.1:" + std::to_string(port);
    for (int i = 0; i < readers + stalled; ++i) {
      const std::string out = (std::filesystem::temp_directory_path() /
                               ("vergence-bench-client-" + std::to_string(::getpid()) + "-" +
                                std::to_string(i) + ".json"))
                                  .string();
      std::vector<std::string> args =
          i < readers
              ? std::vector<std::string>{"node", js + "live_client.mjs", url, "600",
                                         out,    "--until-close"}
              : std::vector<std::string>{"node", js + "live_abuse.mjs", "stall", url, "600"};
      outputs_.push_back(out);
      std::vector<char*> argv;
      for (auto& a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      pid_t pid = 0;
      if (posix_spawnp(&pid, "node", nullptr, nullptr, argv.data(), environ) == 0)
        pids_.push_back(pid);
    }
  }
  ~LiveClients() {
    for (const pid_t p : pids_)
      ::kill(p, SIGTERM);
    for (const pid_t p : pids_)
      ::waitpid(p, nullptr, 0);
    for (const auto& o : outputs_)
      std::filesystem::remove(o);
  }
  LiveClients(const LiveClients&) = delete;
  LiveClients& operator=(const LiveClients&) = delete;

 private:
  std::vector<pid_t> pids_;
  std::vector<std::string> outputs_;
};

// The resident memory of this process (VmRSS), in MiB.
double resident_mib() {
  std::ifstream in{"/proc/self/status"};
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// One simulated run of a scenario as `vergence run --scenario NAME --seed 1 --quiet` does it;
// `record` as `vergence run` records it (a queued Recorder), or with --no-record; `live` with
// the live view's server and sink as `--live` has them (the caller's clients connected to it).
RunSummary run_scenario(const std::string& name, bool record = false,
                        const std::shared_ptr<vergence::live::Server>& live = nullptr,
                        double paced_s = 0.0) {
  const vergence::scenario::CheckedScenario checked = checked_scenario(name);
  app::PipelineInputs in = inputs_of(checked);
  // ctest's brief run: the first 20 simulated seconds.
  if (std::getenv("VERGENCE_BENCH_BRIEF") != nullptr)
    in.scenario.max_sim_time_s = std::min(in.scenario.max_sim_time_s, 20.0);
  vergence::sim::SimRobotOptions so;
  so.robot_file = checked.scenario.robot;
  so.head_geometry_file = checked.scenario.head_geometry;
  so.world_file = checked.scenario.world;
  so.seed = in.seed;
  // Paced to the wall clock (`--realtime`) for its first paced_s simulated seconds.
  if (paced_s > 0.0) {
    so.realtime = true;
    in.scenario.max_sim_time_s = std::min(in.scenario.max_sim_time_s, paced_s);
  }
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
        if (live) bus.attach_queued(std::make_shared<vergence::live::LiveSink>(live), 1024);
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
  double process_s = 0.0;
  double thread_s = 0.0;
  RunSummary last;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_s();
    const double thread_start = cpu_s(CLOCK_THREAD_CPUTIME_ID);
    last = run();
    process_s += process_cpu_s() - cpu_start;
    thread_s += cpu_s(CLOCK_THREAD_CPUTIME_ID) - thread_start;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wall_s += wall;
    sim_s += last.sim_time_s;
    state.SetIterationTime(wall);
  }
  state.counters["real_time_factor"] = wall_s > 0.0 ? sim_s / wall_s : 0.0;
  state.counters["real_time_factor_cpu"] = process_s > 0.0 ? sim_s / process_s : 0.0;
  state.counters["real_time_factor_thread"] = thread_s > 0.0 ? sim_s / thread_s : 0.0;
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

// The same run served live (issue 20's load test): with 0 clients, and with 10, one of which
// subscribes to everything and then reads nothing, as fast as it goes and paced to the wall
// clock. The run's real-time factor should stay within 10 % of the same run's without clients.
// As fast as it goes, the server sends every camera frame to each client at many times the
// real rate, and the clients are node processes on the same cores: the wall clock measures
// them too (real_time_factor_thread: the robot's own loop). resident_growth_mib is what the run
// left in memory beyond what it had before it (bounded: every client is a slot per channel),
// clients_dropped the stalled ones the server let go.
void BM_CorridorRoundTripLive(benchmark::State& state) {
  const auto clients = static_cast<int>(state.range(0));
  // range(1): paced to the wall clock, as `vergence run --realtime --live` is watched (the
  // first 20 simulated seconds; 5 in ctest's brief run): the real-time factor is then 1 unless
  // the run falls behind.
  const double paced_s =
      state.range(1) == 0 ? 0.0 : (std::getenv("VERGENCE_BENCH_BRIEF") != nullptr ? 5.0 : 20.0);
  vergence::live::ServerOptions o;
  o.port = 0;
  auto server = std::make_shared<vergence::live::Server>(o);
  const double rss_before = resident_mib();
  {
    std::optional<LiveClients> nodes;
    if (clients > 0) nodes.emplace(server->port(), clients - 1, 1);
    // The clients connect before the run starts (a late one still gets the latched channels).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds{30};
    while (server->stats().clients < static_cast<std::size_t>(clients) &&
           std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds{20});
    state.counters["clients_connected"] = static_cast<double>(server->stats().clients);
    measure(state, [&] { return run_scenario("corridor-round-trip", false, server, paced_s); });
  }
  const vergence::live::ServerStats st = server->stats();
  state.counters["resident_growth_mib"] = resident_mib() - rss_before;
  state.counters["messages_sent"] = static_cast<double>(st.messages_sent);
  state.counters["messages_replaced"] = static_cast<double>(st.messages_replaced);
  state.counters["clients_dropped"] = static_cast<double>(st.dropped_stalled);
}
BENCHMARK(BM_CorridorRoundTripLive)
    ->ArgNames({"clients", "paced"})
    ->Args({0, 0})
    ->Args({10, 0})
    ->Args({0, 1})
    ->Args({10, 1})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();
