// `vergence run`: the whole active-vision robot on a scenario (config/scenarios/). Without a
// link option, in simulation: vergence-hil's firmware core and plant in lockstep with the host
// pipeline, talking headlink through the stream framing, the world renderer as the cameras.
// With --can, --usb or --serial, on a robot: the same pipeline with the head controller behind
// that link and the cameras from VideoCapture (--left, --right), the head model from the
// calibration file (--head-geometry); the scenario's world file is then only the list of
// landmarks. Writes metrics.json, the TUM trajectories, map.yaml and report.html into --out
// (on a robot the metrics that need the ground truth are null).
// A scenario of kind cooperative-grid (two-vehicles-campus) runs two vehicle processes instead,
// each `vergence run --vehicle NAME` (a hidden option), meeting over Cyclone DDS on loopback.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/active/landmark_file.hpp"
#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/app/link_options.hpp"
#include "vergence/app/live_option.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/live/live_sink.hpp"
#include "vergence/nav/navigator.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/report/report.hpp"
#include "vergence/robot/client_robot.hpp"
#include "vergence/robot/estop_guard.hpp"
#include "vergence/robot/headlink_frames.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/error.hpp"
#include "vergence/vision/head.hpp"
#include "vergence/vision/video_source.hpp"
#if VERGENCE_WITH_SIM
#include "replay_vehicles.hpp"
#include "vergence/sim/campus.hpp"
#include "vergence/sim/sim_robot.hpp"
#include "vergence/sim/world_files.hpp"
#endif

#include <nlohmann/json.hpp>

#include <fstream>

namespace {

using vergence::app::CommandError;

struct RunArgs {
  std::string scenario;
  std::uint64_t seed = 1;
  std::string seeds;  // cooperative-grid: FIRST-LAST, one run per seed and a summary
  std::string out;
  std::string config_dir = VERGENCE_CONFIG_DIR;
  bool realtime = false;
  bool quiet = false;
  double duration_s = 0.0;  // 0: the scenario's max_sim_time_s
  // On a robot:
  vergence::app::LinkOptions link;
  std::string left_camera = "0";
  std::string right_camera = "1";
  std::string gpio_file;              // robot: the GPIO lines (the e-stop input)
  std::string head_geometry;          // the host's head model; default: the scenario's
  std::string on_link_loss = "stop";  // robot: "stop" (exit 3) or "pause" (wait, go on)
  std::string record;                 // the recording; default OUT/run.mcap
  bool no_record = false;
  std::string live;              // [ADDR:]PORT of the live view's server; empty: none
  std::vector<std::string> set;  // --set key=value: the scenario's options changed
  // Cooperative-grid scenarios: set by the parent for its two vehicle processes.
  std::string vehicle;
  std::uint32_t dds_domain = 0;
  std::string dds_prefix;
};

extern "C" char** environ;

// The recorder's queue (messages): a few seconds of a simulated run's frames at full speed.
constexpr std::size_t kRecorderQueue = 4096;
// The live view's queue: it only hands messages to the server's thread, and drops the oldest
// when the run outpaces it.
constexpr std::size_t kLiveQueue = 1024;

// --out is a folder the run can write into, or one that can be created: checked before the run
// starts, so that minutes of a run are not lost to a typo at the end. Nothing is left behind:
// the probe (a file in an existing folder, a folder in the nearest existing parent) is removed.
void check_output_dir(const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path dir{out};
  const std::string probe_name = ".vergence-write-probe-" + std::to_string(::getpid());
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) {
      const std::string what = fs::is_regular_file(st)     ? "a file"
                               : fs::is_character_file(st) ? "a character device"
                               : fs::is_block_file(st)     ? "a block device"
                               : fs::is_fifo(st)           ? "a FIFO"
                               : fs::is_socket(st)         ? "a socket"
                                                           : "not a folder";
      throw vergence::app::usage_error(
          "--out " + out + ": is " + what +
          "; give a folder for metrics.json and the other outputs (it is created if missing)");
    }
    const std::string probe = (dir / probe_name).string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0)
      throw vergence::app::usage_error("--out " + out + ": cannot write into this folder (" +
                                       std::strerror(errno) +
                                       "); give a folder you can write into");
    ::close(fd);
    ::unlink(probe.c_str());
    return;
  }
  // Missing: the nearest existing parent must be a folder the run can create it in.
  fs::path parent = fs::absolute(dir, ec).parent_path();
  while (!parent.empty() && parent != parent.root_path() && !fs::exists(parent, ec))
    parent = parent.parent_path();
  if (!fs::is_directory(parent, ec))
    throw vergence::app::usage_error("--out " + out + ": cannot be created: " + parent.string() +
                                     " is not a folder");
  const std::string probe = (parent / probe_name).string();
  if (::mkdir(probe.c_str(), 0700) != 0)
    throw vergence::app::usage_error("--out " + out + ": cannot be created in " + parent.string() +
                                     " (" + std::strerror(errno) +
                                     "); give a folder you can write into");
  ::rmdir(probe.c_str());
}

// SIGINT and SIGTERM of a run: the first asks the pipeline to stop at its next step (the
// outputs are then written with what was known, and the run exits 4); a second one ends the
// process at once, as the default action would have.
// A vehicle process of a cooperative-grid run only notes its signals: it hears the terminal's
// Ctrl-C and then its parent's SIGTERM, and the second must not kill it before it has written.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal != 0) {
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  g_stop_signal = sig;
}

extern "C" void note_stop_signal(int sig) {
  if (g_stop_signal == 0) g_stop_signal = sig;
}

void catch_stop_signals(bool second_one_kills = true) {
  struct sigaction sa {};
  sa.sa_handler = second_one_kills ? on_stop_signal : note_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

#if VERGENCE_WITH_SIM
// One run of the two vehicle processes with `seed`, its outputs in `out`.
void run_vehicle_pair(const RunArgs& a, const std::filesystem::path& file,
                      const vergence::sim::CampusScenario& sc, std::uint64_t seed,
                      const std::string& out) {
  namespace sim = vergence::sim;
  std::fprintf(stderr, "run: scenario %s (seed %llu): %s\n", sc.name.c_str(),
               static_cast<unsigned long long>(seed), sc.description.c_str());
  // No DDS traffic may leave the machine: loopback interface, no multicast, the one unicast
  // peer 127.0.0.1; a domain and topic prefix of this run's own keep parallel runs apart.
  const std::filesystem::path dds_config =
      std::filesystem::path(a.config_dir) / "dds" / "cyclonedds-loopback.xml";
  if (!std::filesystem::exists(dds_config))
    throw CommandError{dds_config.string() + ": missing (the loopback-only DDS configuration)", 2};
  ::setenv("CYCLONEDDS_URI", ("file://" + std::filesystem::absolute(dds_config).string()).c_str(),
           1);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw CommandError{out + ": cannot create the output directory: " + ec.message()};
  const std::string domain = std::to_string(1 + ::getpid() % 200);
  const std::string prefix = "campus" + std::to_string(::getpid()) + "_";
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  // The live view: each vehicle serves its own stream, the first on --live's port, the next on
  // the port after it (any free port each with port 0). Checked here, before any vehicle
  // starts: a port in use or a bad address is the command's usage error (exit 2).
  std::vector<std::string> live_at;
  if (!a.live.empty()) {
    const vergence::live::ServerOptions first = [&] {
      try {
        return vergence::live::listen_options(a.live);
      } catch (const vergence::live::ServerError& e) {
        throw vergence::app::usage_error("--live " + a.live + ": " + e.what());
      }
    }();
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
      vergence::live::ServerOptions o = first;
      if (first.port != 0) o.port = static_cast<std::uint16_t>(first.port + i);
      try {
        const vergence::live::Server probe{o};  // listens, and lets go at once
      } catch (const vergence::live::ServerError& e) {
        throw vergence::app::usage_error("--live " + a.live + ": vehicle " + sc.vehicles[i].name +
                                         ": " + e.what());
      }
      live_at.push_back(o.address + ":" + std::to_string(o.port));
    }
  }
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<pid_t> children;
  for (const auto& v : sc.vehicles) {
    std::vector<std::string> args{exe,
                                  "run",
                                  "--scenario",
                                  file.string(),
                                  "--seed",
                                  std::to_string(seed),
                                  "--out",
                                  out,
                                  "--config",
                                  a.config_dir,
                                  "--vehicle",
                                  v.name,
                                  "--dds-domain",
                                  domain,
                                  "--dds-prefix",
                                  prefix};
    if (a.quiet) args.push_back("--quiet");
    if (a.no_record) args.push_back("--no-record");
    if (!live_at.empty()) {
      args.push_back("--live");
      args.push_back(live_at[children.size()]);
    }
    for (const std::string& text : a.set) {  // checked above: each vehicle reads them again
      args.push_back("--set");
      args.push_back(text);
    }
    std::vector<char*> argv;
    for (auto& s : args)
      argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
      for (const pid_t c : children)
        ::kill(c, SIGTERM);
      throw CommandError{"cannot start the vehicle process for " + v.name};
    }
    children.push_back(pid);
  }
  // SIGINT or SIGTERM of the parent goes on to the vehicles: they stop at their next scan and
  // write what they know, and the run's outputs are made from that (exit 4). A second signal
  // ends the parent at once; the vehicles still end and write their own files.
  catch_stop_signals();
  bool forwarded = false;
  const auto forward_stop = [&] {
    if (forwarded || g_stop_signal == 0) return;
    forwarded = true;
    for (const pid_t c : children)
      ::kill(c, SIGTERM);
  };
  std::string failed;
  for (std::size_t i = 0; i < children.size(); ++i) {
    int status = 0;
    pid_t done = 0;
    while ((done = ::waitpid(-1, &status, WNOHANG)) == 0) {
      forward_stop();
      const timespec tick{0, 50'000'000};  // a signal cuts it short; at most 50 ms late
      ::nanosleep(&tick, nullptr);
    }
    if (done < 0) break;
    const bool stopped_as_asked =
        g_stop_signal != 0 && WIFEXITED(status) &&
        WEXITSTATUS(status) == vergence::app::code(vergence::app::Exit::interrupted);
    const bool ok = (WIFEXITED(status) && WEXITSTATUS(status) == 0) || stopped_as_asked;
    if (!ok && failed.empty()) {
      for (std::size_t j = 0; j < children.size(); ++j) {
        if (children[j] == done) {
          failed =
              sc.vehicles[j].name +
              (WIFSIGNALED(status) ? " (killed by signal " + std::to_string(WTERMSIG(status)) + ")"
                                   : " (exit status " + std::to_string(WEXITSTATUS(status)) + ")");
        } else {
          ::kill(children[j], SIGTERM);  // it would wait for its peer until the timeout
        }
      }
    }
  }
  if (!failed.empty()) throw CommandError{"the process of vehicle " + failed + " failed"};
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const int stop_signal = g_stop_signal;
  const std::string interrupted_by = stop_signal != 0 ? signal_name(stop_signal) : "";
  if (stop_signal != 0) {
    try {
      sim::write_campus_outputs(sc, out, seed, wall, interrupted_by);
    } catch (const std::exception& e) {
      throw vergence::app::job_error(e.what());
    }
    throw CommandError{
        "interrupted by " + interrupted_by + "; outputs with what was known in " + out,
        vergence::app::code(vergence::app::Exit::interrupted)};
  }
  try {
    sim::write_campus_outputs(sc, out, seed, wall);
    std::ifstream mf{std::filesystem::path(out) / "metrics.json"};
    const auto m = nlohmann::json::parse(mf);
    const auto num = [&](const char* k) {
      return m[k].is_null() ? std::nan("") : m[k].get<double>();
    };
    std::printf(
        "run: %s done: %.1f s simulated in %.1f s; merge error %.2f m, %.2f deg (converged "
        "after %.1f s); moving-object recall %.2f alone, %.2f cooperating (precision %.2f)\n",
        sc.name.c_str(), sc.duration_s, wall, num("merge_translation_error_m"),
        num("merge_rotation_error_rad") * 180.0 / 3.141592653589793, num("merge_converged_after_s"),
        num("moving_objects_recall_single"), num("moving_objects_recall_coop"),
        num("moving_objects_precision_coop"));
  } catch (const std::exception& e) {
    throw CommandError{e.what()};
  }
  std::printf("run: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

// `--seeds FIRST-LAST`: the seeds, in order.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  const auto dash = text.find('-');
  std::uint64_t first = 0;
  std::uint64_t last = 0;
  const auto parse = [](const std::string& t, std::uint64_t& v) {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 18)
      return false;
    v = std::stoull(t);
    return true;
  };
  if (dash == std::string::npos || !parse(text.substr(0, dash), first) ||
      !parse(text.substr(dash + 1), last) || last < first || last - first >= 1000) {
    throw vergence::app::usage_error("--seeds " + text +
                                     ": expected FIRST-LAST, e.g. 1-10 (at most 1000 seeds)");
  }
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = first; s <= last; ++s)
    seeds.push_back(s);
  return seeds;
}

// The parent of a cooperative-grid run: DDS confined to loopback, one process per vehicle.
void run_cooperative(const RunArgs& a, const std::filesystem::path& file) {
  namespace app = vergence::app;
  namespace sim = vergence::sim;
  sim::CampusScenario sc;
  try {
    std::vector<vergence::scenario::Setting> settings;
    for (const std::string& text : a.set)
      settings.push_back(vergence::scenario::parse_setting(text));
    sc = sim::load_campus_scenario(file, settings);
    (void)sim::check_campus_references(sc);  // a bad world or reference fails here, once
  } catch (const std::exception& e) {
    throw CommandError{e.what(), 2};
  }
  const std::string out = a.out.empty() ? "run-" + sc.name : a.out;
  if (!a.record.empty())
    throw vergence::app::usage_error(
        "--record " + a.record + ": a cooperative-grid run writes one recording per vehicle, " +
        "OUT/vehicle-<name>.mcap; give --out, or --no-record for none");
  check_output_dir(out);
  if (!a.vehicle.empty()) {
    sim::CampusVehicleOptions vo;
    vo.seed = a.seed;
    vo.out_dir = out;
    vo.dds_domain = a.dds_domain;
    vo.topic_prefix = a.dds_prefix;
    vo.progress = !a.quiet;
    catch_stop_signals(/*second_one_kills=*/false);
    vo.stop_requested = [] { return g_stop_signal != 0; };
    // The vehicle's own recording (docs/recording.md), OUT/vehicle-<name>.mcap: what it read and
    // what the other sent it, so that `vergence replay` runs it again alone.
    vergence::topics::Bus bus;
    std::shared_ptr<vergence::record::Recorder> recorder;
    if (!a.no_record) {
      const std::filesystem::path recording =
          std::filesystem::path{out} / ("vehicle-" + a.vehicle + ".mcap");
      try {
        std::filesystem::create_directories(out);
        recorder = std::make_shared<vergence::record::Recorder>(recording);
        const sim::CampusVehicle* other = nullptr;
        for (const auto& v : sc.vehicles)
          if (v.name != a.vehicle) other = &v;
        vergence::record::Metadata run{
            {"kind", "cooperative-grid"},
            {"scenario", std::filesystem::absolute(file).string()},
            {"seed", std::to_string(a.seed)},
            {"vehicle", a.vehicle},
            {"other", other != nullptr ? other->name : ""},
            {"robot", a.dds_prefix + a.vehicle},
            {"other_robot", a.dds_prefix + (other != nullptr ? other->name : "")}};
        // The origin of /<name>/gps/fix's tangent plane: a reader turns the fixes back into
        // the global frame's metres with it.
        vergence::app::put_datum(run, sc.datum);
        if (!sc.settings.empty()) run["set"] = vergence::scenario::settings_text(sc.settings);
        recorder->add_metadata("vergence.run", run);
      } catch (const std::exception& e) {
        throw vergence::app::usage_error("run[" + a.vehicle + "]: " + e.what());
      }
      bus.attach_queued(recorder, kRecorderQueue);
    }
    // The live view of this vehicle (the parent gave each vehicle its own port).
    if (!a.live.empty()) {
      const std::string who = "run[" + a.vehicle + "]";
      bus.attach_queued(std::make_shared<vergence::live::LiveSink>(
                            vergence::app::start_live_server(a.live, who.c_str(), false)),
                        kLiveQueue);
    }
    vo.bus = &bus;
    bool completed = false;
    try {
      completed = sim::run_campus_vehicle(sc, a.vehicle, vo);
    } catch (const std::exception& e) {
      bus.close();
      throw CommandError{"run[" + a.vehicle + "]: " + e.what()};
    }
    bus.close();
    for (const auto& st : bus.stats())
      if (st.dropped > 0 || !st.error.empty())
        std::fprintf(stderr, "run[%s]: sink %s: %llu messages dropped%s%s\n", a.vehicle.c_str(),
                     st.name.c_str(), static_cast<unsigned long long>(st.dropped),
                     st.error.empty() ? "" : ", ", st.error.c_str());
    if (!completed)
      throw CommandError{"run[" + a.vehicle + "]: interrupted by " + signal_name(g_stop_signal),
                         vergence::app::code(vergence::app::Exit::interrupted)};
    return;
  }
  if (a.seeds.empty()) {
    run_vehicle_pair(a, file, sc, a.seed, out);
    return;
  }
  // Several seeds: each in OUT/seed-<n>, one after the other, then the summary over them.
  const std::vector<std::uint64_t> seeds = parse_seeds(a.seeds);
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> done;
  const auto summary = [&] {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    try {
      sim::write_campus_seeds_summary(sc, out, done, wall);
    } catch (const std::exception& e) {
      throw CommandError{e.what()};
    }
  };
  for (const std::uint64_t seed : seeds) {
    try {
      run_vehicle_pair(a, file, sc, seed,
                       (std::filesystem::path{out} / ("seed-" + std::to_string(seed))).string());
    } catch (const CommandError&) {
      if (!done.empty()) summary();  // what the seeds before it found is kept
      throw;
    }
    done.push_back(seed);
  }
  summary();
  std::ifstream mf{std::filesystem::path(out) / "metrics.json"};
  const auto m = nlohmann::json::parse(mf);
  const auto mean = [&](const char* k) {
    return m["mean"][k].is_null() ? std::nan("") : m["mean"][k].get<double>();
  };
  std::printf(
      "run: %s over seeds %s: mean moving-object precision %.2f, recall %.2f (cooperating); "
      "%d of %zu merges within two cells and 1 deg\n",
      sc.name.c_str(), a.seeds.c_str(), mean("moving_objects_precision_coop"),
      mean("moving_objects_recall_coop"), m["merges_within_tolerance"].get<int>(), seeds.size());
  std::printf("run: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

// The simulated robot: the scenario's plant, head rig and world.
vergence::report::RunRecord run_simulated(
    const RunArgs& a, const vergence::scenario::Scenario& sc, vergence::app::PipelineInputs& in,
    const std::function<void(vergence::topics::Bus&)>& sinks,
    const std::shared_ptr<vergence::record::Recorder>& recorder) {
  namespace app = vergence::app;
  namespace sim = vergence::sim;
  sim::SimRobotOptions so;
  so.robot_file = sc.robot;
  so.head_geometry_file = sc.head_geometry;
  so.world_file = sc.world;
  so.seed = a.seed;
  so.realtime = a.realtime;
  so.slip_scale = sc.slip_scale;
  sim::SimRobot robot{so};
  if (sc.set_head_limits)
    robot.set_head_limits(sc.head_max_velocity_rad_s, sc.head_max_accel_rad_s2);
  std::fprintf(stderr, "run: %s\n", robot.describe().c_str());
  in.landmarks = sim::scene_landmarks(robot.scene());
  // The lockstep link's frames (/headlink/frames) for the recording, as on a robot but stamped
  // on the simulated clock that stamps the rest of the run (the frames' host times are the
  // wall's): every command and all the telemetry the host read, for `vergence head decode`.
  std::optional<vergence::robot::HeadlinkFrameTap> frames;
  const auto with_frames = [&](vergence::topics::Bus& bus) {
    sinks(bus);
    if (recorder != nullptr) {
      auto metadata =
          vergence::robot::headlink_channel_metadata(robot.channel(), robot.node_hello());
      metadata["clock"] = "simulated time, s since the emulated head controller booted";
      recorder->set_channel_metadata(vergence::topics::topic::kHeadlinkFrames, metadata);
    }
    // Tapped when a sink wants the frames or the head's status (/head/status) made of them.
    frames.emplace(robot.channel(), bus, [&robot](const vergence::transport::WireFrame&) {
      return vergence::topics::Time::from_seconds(robot.now_s());
    });
  };
  vergence::report::RunRecord record =
      app::run_pipeline(robot, in, with_frames, [&frames] { frames.reset(); });
  // The plan view of the scene for the report: every vertical surface (walls, doors, box sides)
  // as its footprint on the ground.
  for (const auto& q : robot.scene().quads) {
    if (std::abs(q.u.y()) > 1e-6 || std::abs(q.v.x()) + std::abs(q.v.z()) > 1e-6) continue;
    record.scene_outline.push_back(
        {q.origin.x(), q.origin.z(), q.origin.x() + q.u.x(), q.origin.z() + q.u.z()});
  }
  return record;
}

#else
// Built with -DVERGENCE_WITH_SIM=OFF: no simulator (host/sim, hil/) in this executable.
[[noreturn]] void no_simulator(const std::string& what) {
  throw CommandError{
      "this vergence was built without the simulator (-DVERGENCE_WITH_SIM=OFF): " + what +
          " cannot run here; run on a robot with --can, --usb or --serial, "
          "or build with -DVERGENCE_WITH_SIM=ON",
      2};
}

void run_cooperative(const RunArgs&, const std::filesystem::path& file) {
  no_simulator("the cooperative-grid scenario " + file.string());
}

vergence::report::RunRecord run_simulated(const RunArgs&, const vergence::scenario::Scenario& sc,
                                          vergence::app::PipelineInputs&,
                                          const std::function<void(vergence::topics::Bus&)>&,
                                          const std::shared_ptr<vergence::record::Recorder>&) {
  no_simulator("scenario " + sc.name + " in simulation (no --can, --usb or --serial given)");
}
#endif

// A robot: the head controller behind the link options, the cameras from VideoCapture.
// `recorder` is the run's recording once `sinks` have been attached (none with --no-record).
vergence::report::RunRecord run_on_robot(
    const RunArgs& a, const vergence::scenario::Scenario& sc, vergence::app::PipelineInputs& in,
    const std::function<void(vergence::topics::Bus&)>& sinks,
    const std::shared_ptr<vergence::record::Recorder>& recorder) {
  namespace app = vergence::app;
  // The prior knowledge: the landmarks of the scenario's world file (nothing is rendered).
  try {
    in.landmarks = vergence::active::load_landmarks(sc.world);
  } catch (const std::exception& e) {
    throw CommandError{e.what(), 2};
  }
  const std::unique_ptr<app::Session> session = app::open_session(a.link);
  try {
    vergence::vision::VideoCaptureSource cameras{a.left_camera, a.right_camera};
    // The head model's intrinsics hold for the calibration's image size only.
    cameras.require_frame_sizes({in.head.left.width_px, in.head.left.height_px},
                                {in.head.right.width_px, in.head.right.height_px});
    // The e-stop input (--gpio): an edge quick-stops every axis at once, and the run ends.
    // The camera trigger (--gpio): a pulse before each frame.
    std::unique_ptr<vergence::robot::EstopGuard> estop;
    std::unique_ptr<vergence::gpio::CameraTrigger> trigger;
    vergence::robot::ClientRobotOptions ro;
    ro.pause_on_link_loss = a.on_link_loss == "pause";
    ro.stop_requested = in.stop_requested;
    if (!a.gpio_file.empty()) {
      try {
        const auto gpio = vergence::gpio::load_gpio_config(a.gpio_file);
        if (gpio.estop) {
          estop = std::make_unique<vergence::robot::EstopGuard>(*gpio.estop, *session->client);
          ro.motion_allowed = [&estop] { return estop->motion_allowed(); };
        }
        if (gpio.camera_trigger) {
          trigger = std::make_unique<vergence::gpio::CameraTrigger>(*gpio.camera_trigger,
                                                                    gpio.trigger_pulse);
          ro.trigger = [&trigger] { trigger->pulse(); };
        }
      } catch (const vergence::gpio::GpioError& e) {
        throw CommandError{e.what(), 2};
      }
    }
    vergence::robot::ClientRobot robot{*session->client, cameras, ro};
    if (sc.set_head_limits)
      robot.set_head_limits(sc.head_max_velocity_rad_s, sc.head_max_accel_rad_s2);
    std::fprintf(stderr, "run: %s\n", robot.describe().c_str());
    // The link's frames (/headlink/frames) for a recording, stamped on the robot's clock, with
    // the catalogue and the node's Hello in the channel's metadata; tapped from the start of
    // the run to its end (before the stream closes). The handshake is before the run: its
    // Hello is in the metadata, not in the channel.
    std::optional<vergence::robot::HeadlinkFrameTap> frames;
    const auto with_frames = [&](vergence::topics::Bus& bus) {
      sinks(bus);
      if (recorder != nullptr)
        recorder->set_channel_metadata(
            vergence::topics::topic::kHeadlinkFrames,
            vergence::robot::headlink_channel_metadata(session->client->channel(),
                                                       session->client->node_hello()));
      frames.emplace(session->client->channel(), bus, robot.epoch());
    };
    vergence::report::RunRecord record =
        app::run_pipeline(robot, in, with_frames, [&frames] { frames.reset(); });
    const vergence::robot::ClientRobotStats st = robot.stats();
    std::fprintf(stderr,
                 "run: %llu saccades (%llu refused), %llu frames (%llu with latched head angles), "
                 "%llu telemetry messages lost\n",
                 static_cast<unsigned long long>(st.saccades_planned),
                 static_cast<unsigned long long>(st.saccades_refused),
                 static_cast<unsigned long long>(st.frames),
                 static_cast<unsigned long long>(st.frames_latched),
                 static_cast<unsigned long long>(st.telemetry_lost));
    // What the robot's sources delivered (docs/run-outputs.md).
    record.extra_metrics.emplace_back("camera_frames", static_cast<double>(st.frames));
    record.extra_metrics.emplace_back("camera_frames_latched",
                                      static_cast<double>(st.frames_latched));
    record.extra_metrics.emplace_back("head_axis_states", static_cast<double>(st.axis_states));
    record.extra_metrics.emplace_back("head_telemetry_lost",
                                      static_cast<double>(st.telemetry_lost));
    record.extra_metrics.emplace_back("head_link_pauses", static_cast<double>(st.link_pauses));
    record.extra_metrics.emplace_back("head_link_paused_s", st.link_paused_s);
    return record;
  } catch (const vergence::vision::VisionError& e) {
    throw CommandError{e.what()};
  } catch (const vergence::robot::RobotError& e) {
    throw vergence::app::device_error(e.what());  // the head refused, faulted or did not answer
  } catch (const vergence::link::ClientError& e) {
    throw vergence::app::device_error(e.what());
  }
}

void run(const RunArgs& a) {
  namespace app = vergence::app;
  {
    const std::filesystem::path file =
        vergence::scenario::resolve_scenario(a.scenario, a.config_dir);
    std::string kind;
    try {
      kind = vergence::scenario::scenario_kind(file);
    } catch (const std::exception& e) {
      throw CommandError{e.what(), 2};
    }
    if (kind == "cooperative-grid") {
      if (app::link_given(a.link))
        throw CommandError{file.string() +
                               " is a simulated cooperative-grid scenario; --can, --usb and "
                               "--serial do not apply",
                           2};
      if (a.realtime)
        throw CommandError{
            "--realtime does not apply to a cooperative-grid scenario (the "
            "two vehicle processes advance in lockstep of simulated time)",
            2};
      if (a.duration_s > 0.0)
        throw CommandError{
            "--duration does not apply to a cooperative-grid scenario (its "
            "duration_s sets how long the vehicles drive)",
            2};
      run_cooperative(a, file);
      return;
    }
    if (!a.seeds.empty())
      throw vergence::app::usage_error("--seeds " + a.seeds +
                                       ": one run per seed is for cooperative-grid scenarios; " +
                                       file.string() + " is not one (give --seed)");
    if (kind != "active-slam")
      throw CommandError{file.string() + ": kind: '" + kind +
                             "' is not a kind of scenario (active-slam or cooperative-grid)",
                         2};
  }
  vergence::scenario::Scenario sc;
  vergence::nav::Plan plan;
  vergence::vision::HeadModel head;
  std::vector<vergence::scenario::Setting> settings;
  try {
    for (const std::string& text : a.set)
      settings.push_back(vergence::scenario::parse_setting(text));
    // Every file and label the scenario names is checked here, before anything starts.
    vergence::scenario::CheckedScenario checked = vergence::scenario::load_checked_scenario(
        vergence::scenario::resolve_scenario(a.scenario, a.config_dir),
        /*head_geometry_overridden=*/!a.head_geometry.empty(), settings);
    sc = std::move(checked.scenario);
    plan = std::move(checked.plan);
#if VERGENCE_WITH_SIM
    // The simulation renders the whole world file: all of it is checked here too.
    if (!app::link_given(a.link)) vergence::sim::check_world_file(sc.world);
#endif
    head = vergence::vision::load_head_model(a.head_geometry.empty() ? sc.head_geometry.string()
                                                                     : a.head_geometry);
  } catch (const std::exception& e) {
    throw CommandError{e.what(), 2};
  }
#if !VERGENCE_WITH_SIM
  // Refused before anything is printed or written.
  if (!app::link_given(a.link))
    no_simulator("scenario " + sc.name + " in simulation (no --can, --usb or --serial given)");
#endif
  if (a.duration_s > 0.0) sc.max_sim_time_s = a.duration_s;
  const std::string out = a.out.empty() ? "run-" + sc.name : a.out;
  check_output_dir(out);
  std::fprintf(stderr, "run: scenario %s (seed %llu): %s\n", sc.name.c_str(),
               static_cast<unsigned long long>(a.seed), sc.description.c_str());

  const bool on_robot = app::link_given(a.link);
  app::PipelineInputs in;
  in.scenario = sc;
  in.plan = plan;
  in.head = head;
  in.seed = a.seed;
  catch_stop_signals();
  in.stop_requested = [] { return g_stop_signal != 0; };
  auto& console = app::Console::err();
  double next_line = 0.0;
  if (!a.quiet) {
    in.progress = [&console, on_robot, &next_line](const app::Progress& p) {
      const double rtf = p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0;
      if (!console.terminal() && p.sim_time_s < next_line) return;
      next_line = p.sim_time_s + 10.0;
      char line[160];
      std::snprintf(line, sizeof line,
                    "run: t = %6.1f s %s  %5.1fx real time  %2zu features  fixating %-10s"
                    "  waypoint %zu lap %d",
                    p.sim_time_s, on_robot ? "   " : "sim", rtf, p.features, p.fixation.c_str(),
                    p.waypoint, p.lap + 1);
      console.status(line);
    };
  }
  // The recording (docs/recording.md), fed from a queue so that a slow disk never slows the
  // robot. It is created when the robot is there and the run is about to start: a robot that
  // cannot be reached leaves nothing behind, and a file that cannot be written stops the run
  // before its first step (exit 2).
  std::shared_ptr<vergence::record::Recorder> recorder;
  const auto record_sink = [&](vergence::topics::Bus& bus) {
    if (a.no_record) return;
    const std::filesystem::path file = a.record.empty() ? std::filesystem::path{out} / "run.mcap"
                                                        : std::filesystem::path{a.record};
    try {
      if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
      recorder = std::make_shared<vergence::record::Recorder>(file);
      // What `vergence replay` needs to ask the pipeline what this run asked it.
      char max_time[32];
      std::snprintf(max_time, sizeof max_time, "%.17g", sc.max_sim_time_s);
      vergence::record::Metadata meta{
          {"scenario", sc.file.string()},
          {"seed", std::to_string(a.seed)},
          {"max_sim_time_s", max_time},
          {"head_geometry", a.head_geometry.empty() ? sc.head_geometry.string() : a.head_geometry},
          {"robot", on_robot ? "robot" : "simulation"}};
      // The options changed on the command line (a replay applies them).
      if (!settings.empty()) meta["set"] = vergence::scenario::settings_text(settings);
      recorder->add_metadata("vergence.run", meta);
    } catch (const std::exception& e) {
      throw vergence::app::usage_error(std::string{"--record: "} + e.what());
    }
    bus.attach_queued(recorder, kRecorderQueue);
  };
  // The live view (docs/live.md): its server listens before the run starts, so that a port in
  // use is an error at once; it serves every topic of the stream from a queue of its own.
  std::shared_ptr<vergence::live::Server> live;
  if (!a.live.empty()) live = vergence::app::start_live_server(a.live, "run", false);
  const auto sinks = [&](vergence::topics::Bus& bus) {
    record_sink(bus);
    if (live) bus.attach_queued(std::make_shared<vergence::live::LiveSink>(live), kLiveQueue);
  };
  vergence::report::RunRecord record = on_robot ? run_on_robot(a, sc, in, sinks, recorder)
                                                : run_simulated(a, sc, in, sinks, recorder);
  console.end_status();
  if (recorder && recorder->complete())
    std::fprintf(stderr, "run: recorded %llu messages in %s\n",
                 static_cast<unsigned long long>(recorder->messages()),
                 recorder->path().string().c_str());
  const int stop_signal = g_stop_signal;
  if (stop_signal != 0) record.interrupted_by = signal_name(stop_signal);
  for (const auto& [name, value] : record.extra_metrics)
    if (name == "ended_with_the_cameras" && value > 0)
      std::fprintf(stderr, "run: the cameras have no more frames; the run ends there\n");
  try {
    vergence::report::write_run_outputs(record, out);
  } catch (const std::exception& e) {
    throw vergence::app::job_error(e.what());
  }
  const vergence::report::Metrics m = vergence::report::compute_metrics(record);
  if (stop_signal != 0) {
    char when[64];
    std::snprintf(when, sizeof when, "%.1f", m.sim_time_s);
    throw CommandError{std::string{"interrupted by "} + signal_name(stop_signal) +
                           " at t = " + when + " s; outputs with what was known in " + out,
                       vergence::app::code(vergence::app::Exit::interrupted)};
  }
  if (record.head_faulted_at_s) {
    throw vergence::app::device_error(record.head_faulted_message +
                                      "; the run ended there, outputs with what was known in " +
                                      out);
  }
  if (record.head_link_lost_at_s) {
    throw vergence::app::device_error(record.head_link_lost_message +
                                      "; the run ended there, outputs with what was known in " +
                                      out);
  }
  if (on_robot) {
    std::printf(
        "run: %s done on the robot: %.1f s; no ground truth; %llu features, %llu measurements, "
        "%llu fixation switches\n",
        sc.name.c_str(), m.sim_time_s, static_cast<unsigned long long>(m.features_initialised),
        static_cast<unsigned long long>(m.measurements),
        static_cast<unsigned long long>(m.fixation_switches));
  } else {
    std::printf(
        "run: %s done: %.1f s simulated in %.1f s (%.1fx real time); final error %.3f m, %.2f "
        "deg; mean robot NEES %.2f (95%% bound %.2f); %llu features, %llu measurements, %llu "
        "fixation switches\n",
        sc.name.c_str(), m.sim_time_s, m.wall_time_s, m.real_time_factor, m.final_position_error_m,
        m.final_heading_error_rad * 180.0 / 3.141592653589793, m.mean_robot_nees,
        m.robot_nees_bound_95, static_cast<unsigned long long>(m.features_initialised),
        static_cast<unsigned long long>(m.measurements),
        static_cast<unsigned long long>(m.fixation_switches));
  }
  std::printf("run: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

const vergence::app::CommandRegistration reg{
    "run", [](CLI::App& top) {
      auto args = std::make_shared<RunArgs>();
      auto* c = top.add_subcommand(
          "run",
          "Run the active-vision robot on a scenario in simulation (firmware core + plant + "
          "rendered cameras, headlink between them), or on a robot with --can, --usb or "
          "--serial and the cameras --left/--right, and write metrics.json, trajectory_est.tum, "
          "trajectory_gt.tum, map.yaml and report.html. A cooperative-grid scenario "
          "(two-vehicles-campus) runs two vehicles as two processes that map, localise and "
          "merge their grids over Cyclone DDS confined to loopback, and writes metrics.json, "
          "report.html and each vehicle's maps (map_server PGM + YAML) before and after "
          "merging");
      c->add_option("--scenario", args->scenario,
                    "scenario name (config/scenarios/NAME.yaml) or path to a scenario file")
          ->required();
      c->add_option("--seed", args->seed, "seed of every noise source")
          ->capture_default_str()
          ->check(vergence::app::unsigned_integer());
      c->add_option("--seeds", args->seeds,
                    "FIRST-LAST (cooperative-grid scenarios): one run per seed, each in "
                    "OUT/seed-<n>, and OUT/metrics.json and OUT/report.html over them (each "
                    "seed's numbers and their means)")
          ->excludes("--seed");
      c->add_option("--out", args->out, "output directory (default ./run-NAME)");
      c->add_option("--config", args->config_dir, "configuration directory")->capture_default_str();
      c->add_flag("--realtime", args->realtime, "pace the simulation to the wall clock");
      c->add_option("--duration", args->duration_s,
                    "end the run after this many seconds (simulated, or on a robot of the "
                    "wall clock), whether or not the plan is done; default: the scenario's "
                    "max_sim_time_s")
          ->check(vergence::app::positive_number());
      c->add_flag("--quiet", args->quiet, "no progress line");
      c->add_option("--record", args->record,
                    "the recording of the run (MCAP, docs/recording.md; default OUT/run.mcap)");
      c->add_flag("--no-record", args->no_record, "no recording")->excludes("--record");
      c->add_option("--live", args->live,
                    "[ADDR:]PORT: serve the run live to Foxglove or Lichtblick (Foxglove "
                    "WebSocket protocol, docs/live.md) on this port, of 127.0.0.1 unless an "
                    "address is given");
      c->add_option("--set", args->set,
                    "KEY=VALUE: one of the scenario file's options changed (repeatable; a dotted "
                    "key for a nested one, e.g. head_limits.max_velocity_rad_s=2), checked as the "
                    "file is; recorded in the run's recording")
          ->allow_extra_args(false);
      vergence::app::add_link_options(c, args->link);
      for (auto* o : c->get_options()) {
        const std::string name = o->get_name();
        if (name == "--can" || name == "--usb" || name == "--serial" || name == "--baud" ||
            name == "--node" || name == "--timeout")
          o->group("Robot (instead of the simulation)");
      }
      c->add_option("--left", args->left_camera,
                    "left camera on a robot: a V4L2 device (index or /dev/videoN), a video file "
                    "or an image sequence such as frames/left_%04d.png")
          ->capture_default_str()
          ->group("Robot (instead of the simulation)");
      c->add_option("--gpio", args->gpio_file,
                    "robot: a YAML file with a gpio: section (host/gpio/lines.hpp): its estop "
                    "line quick-stops every axis on its edge and ends the run, its "
                    "camera_trigger line is pulsed before each frame");
      c->add_option("--right", args->right_camera, "right camera on a robot (as --left)")
          ->capture_default_str()
          ->group("Robot (instead of the simulation)");
      c->add_option("--on-link-loss", args->on_link_loss,
                    "robot: what a lost head controller (no telemetry for 0.5 s) does: stop "
                    "(the run ends there, outputs written, exit 3) or pause (hold the run until "
                    "the node answers again, make the head ready again and go on; SIGINT or "
                    "SIGTERM ends the wait)")
          ->check(CLI::IsMember({"stop", "pause"}))
          ->capture_default_str()
          ->group("Robot (instead of the simulation)");
      c->add_option("--head-geometry", args->head_geometry,
                    "the head's calibration (OpenCV YAML, as config/robot/head-geometry.yaml): "
                    "the host's head model (default: the scenario's head_geometry)");
      // The two vehicle processes of a cooperative-grid run (set by the parent; hidden).
      c->add_option("--vehicle", args->vehicle)->group("");
      c->add_option("--dds-domain", args->dds_domain)->group("");
      c->add_option("--dds-prefix", args->dds_prefix)->group("");
      c->callback([args] { run(*args); });
    }};

}  // namespace
