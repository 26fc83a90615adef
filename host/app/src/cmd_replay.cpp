// `vergence replay FILE.mcap --out DIR`: the recorded run again, with no robot and no emulator.
// The recording's robot calls and frames stand in for the robot (robot::ReplayRobot); the
// scenario, seed and length are the recording's own (its "vergence.run" metadata) unless given.
// Same code, same options: the same estimate, bit for bit, and the same outputs as `run`
// (metrics.json, the TUM files, map.yaml, report.html, and a new recording). A changed scenario
// (--scenario) is how a change is tried on old data: the replay says where it left the
// recording and goes on from the recorded frames.
// --to ends the replay there, as a run that ended there; --from is a seek (the run replayed
// from its start as fast as it goes, the sinks fed from S on: the head's images depend on what it
// decided before, so the filter cannot start fresh at S); --realtime paces it to the recorded
// time; --set key=value changes one of the scenario's options (scenario.hpp, Setting). The
// parsing and checking of those is apart from the vision pipeline (a grid vehicle's replay takes
// the same options).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "replay_vehicles.hpp"
#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/app/live_option.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/live/live_sink.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/record/replay_options.hpp"
#include "vergence/record/stream_reader.hpp"
#include "vergence/report/report.hpp"
#include "vergence/robot/port_log.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/head.hpp"

namespace {

using vergence::app::CommandError;
namespace app = vergence::app;
namespace record = vergence::record;
namespace topic = vergence::topics::topic;

struct ReplayArgs {
  std::vector<std::string> files;  // the recordings (one for the vision robot)
  std::string out;
  std::string scenario;  // default: the recording's
  std::string config_dir = VERGENCE_CONFIG_DIR;
  std::string record;
  bool no_record = false;
  bool quiet = false;
  std::string live;  // [ADDR:]PORT of the live view; empty: none
  // What every kind of replay takes (add_replay_options):
  double from_s = 0.0, to_s = 0.0;  // given when counted on the command line
  bool realtime = false;
  std::vector<std::string> set;
};

// --- the options of every kind of replay ----------------------------------------------------

// --from, --to, --realtime, --set, parsed and checked as far as can be without the recording.
struct ReplayOptions {
  record::ReplayWindow window;
  bool realtime = false;
  std::vector<vergence::scenario::Setting> settings;
};

void add_replay_options(CLI::App* c, ReplayArgs& a) {
  c->add_option("--from", a.from_s,
                "seconds of the recorded run: a seek. The run is replayed from its start as fast "
                "as it goes and only from S on reach the outputs, the new recording and "
                "--realtime's pacing (an active head's images depend on its own earlier "
                "decisions: the filter cannot start fresh at S); the estimate from S on is the "
                "full replay's");
  c->add_option("--to", a.to_s,
                "seconds of the recorded run: the replay ends there (the first step at or after "
                "S), with the outputs of a run that ended there");
  c->add_flag("--realtime", a.realtime,
              "pace the replay to the recorded time (from --from on), on the steady clock");
  c->add_option("--set", a.set,
                "KEY=VALUE: one of the scenario's options changed (repeatable; a dotted key for "
                "a nested one, e.g. head_limits.max_velocity_rad_s=2): how a change is tried on "
                "the recorded data; checked as the scenario file is")
      ->allow_extra_args(false);
}

ReplayOptions replay_options(const ReplayArgs& a, const CLI::App& c) {
  ReplayOptions o;
  if (c.count("--from") > 0) o.window.from_s = a.from_s;
  if (c.count("--to") > 0) o.window.to_s = a.to_s;
  o.realtime = a.realtime;
  try {
    // Negative times and an empty window, before the recording is read.
    record::check_window(o.window, std::numeric_limits<double>::infinity());
    for (const std::string& text : a.set)
      o.settings.push_back(vergence::scenario::parse_setting(text));
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  return o;
}

// The window against the recording, whose last moment is end_s.
void check_in_recording(const ReplayOptions& o, const std::string& file, double end_s) {
  try {
    record::check_window(o.window, end_s);
  } catch (const std::invalid_argument& e) {
    throw app::usage_error(file + ": " + e.what());
  }
}

// A value of the recording's "vergence.run" metadata (what the run was asked); "" if none.
std::string metadata_value(const record::Reader& r, const std::string& key) {
  for (const auto& m : r.metadata())
    if (m.name == "vergence.run")
      if (const auto it = m.metadata.find(key); it != m.metadata.end()) return it->second;
  return {};
}

bool sets(const std::vector<vergence::scenario::Setting>& settings, const std::string& key) {
  for (const auto& s : settings)
    if (s.key == key) return true;
  return false;
}

std::string seconds_text(double t_s) {
  char s[32];
  std::snprintf(s, sizeof s, "%.17g", t_s);
  return s;
}

// --- the vision robot's replay --------------------------------------------------------------

void run_vision_replay(const ReplayArgs& a, const std::string& file, const ReplayOptions& opt) {
  auto& console = app::Console::err();
  // The recording: what the robot answered, and what the run was.
  std::unique_ptr<record::Reader> reader;
  vergence::robot::PortLog log;
  std::string recorded_scenario;
  try {
    reader = std::make_unique<record::Reader>(file);
    if (!reader->recovery().indexed)
      console.message("replay: %s", reader->recovery().summary.c_str());
    record::ReadFilter f;
    f.topics = {std::string{topic::kRobotPort}, std::string{topic::kLeftImage},
                std::string{topic::kRightImage}, std::string{topic::kSurveyImage},
                std::string{topic::kRunInfo}};
    const record::StreamReadStats stats =
        record::read_stream(*reader, f, [&](const vergence::topics::Message& m) {
          if (const auto* info = m.get<vergence::topics::RunInfo>())
            recorded_scenario = info->scenario;
          log.add(m);
        });
    for (const auto& [t, n] : stats.undecodable)
      console.message("replay: %s: skipped %llu messages of %s that do not decode (first: %s)",
                      file.c_str(), static_cast<unsigned long long>(n), t.c_str(),
                      stats.first_error.at(t).c_str());
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  if (log.calls.empty())
    throw app::usage_error(file +
                           ": no robot calls (/robot/port) to replay: not a recording of `vergence "
                           "run`, or one made before recordings held them");
  // The recording's time base is the run's: its last robot call is its end.
  check_in_recording(opt, file, log.calls.back().header.stamp.seconds());
  std::string scenario_file = a.scenario;
  if (scenario_file.empty()) scenario_file = metadata_value(*reader, "scenario");
  if (scenario_file.empty()) scenario_file = recorded_scenario;
  if (scenario_file.empty())
    throw app::usage_error(file + ": names no scenario; give one with --scenario");
  const std::string seed_text = metadata_value(*reader, "seed");
  const std::string max_time_text = metadata_value(*reader, "max_sim_time_s");
  const std::string head_file = metadata_value(*reader, "head_geometry");

  // The options the run had (its own --set, with its scenario), then the ones given here.
  std::vector<vergence::scenario::Setting> settings;
  app::PipelineInputs in;
  try {
    if (a.scenario.empty())
      settings = vergence::scenario::parse_settings_text(metadata_value(*reader, "set"));
    settings.insert(settings.end(), opt.settings.begin(), opt.settings.end());
    const auto checked = vergence::scenario::load_checked_scenario(
        vergence::scenario::resolve_scenario(scenario_file, a.config_dir), false, settings);
    in.scenario = checked.scenario;
    in.plan = checked.plan;
    in.landmarks = checked.landmarks;
    in.head = vergence::vision::load_head_model(head_file.empty() || !a.scenario.empty()
                                                    ? checked.scenario.head_geometry.string()
                                                    : head_file);
    if (!seed_text.empty()) in.seed = std::stoull(seed_text);
    if (!max_time_text.empty() && a.scenario.empty() && !sets(opt.settings, "max_sim_time_s"))
      in.scenario.max_sim_time_s = std::stod(max_time_text);
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  // --to: a run that ended there (its time limit).
  if (opt.window.to_s) in.scenario.max_sim_time_s = *opt.window.to_s;
  const std::string out = a.out;
  std::shared_ptr<record::Recorder> recorder;
  try {
    std::filesystem::create_directories(out);
    if (!a.no_record) {
      recorder = std::make_shared<record::Recorder>(a.record.empty()
                                                        ? std::filesystem::path{out} / "run.mcap"
                                                        : std::filesystem::path{a.record});
      // As `run` writes it, so that the replay can be replayed; and what this replay was.
      record::Metadata meta{{"scenario", in.scenario.file.string()},
                            {"seed", std::to_string(in.seed)},
                            {"max_sim_time_s", seconds_text(in.scenario.max_sim_time_s)},
                            {"head_geometry", head_file.empty() || !a.scenario.empty()
                                                  ? in.scenario.head_geometry.string()
                                                  : head_file},
                            {"robot", "replay"},
                            {"replay_of", file}};
      if (!settings.empty()) meta["set"] = vergence::scenario::settings_text(settings);
      if (opt.window.from_s) meta["from_s"] = seconds_text(*opt.window.from_s);
      if (opt.window.to_s) meta["to_s"] = seconds_text(*opt.window.to_s);
      recorder->add_metadata("vergence.run", meta);
    }
  } catch (const std::exception& e) {
    throw app::usage_error(std::string{"--out/--record: "} + e.what());
  }
  std::fprintf(stderr, "replay: %s: %zu robot calls, %zu stereo frames, scenario %s (seed %llu)\n",
               file.c_str(), log.calls.size(), log.left.size(), in.scenario.name.c_str(),
               static_cast<unsigned long long>(in.seed));
  for (const auto& s : opt.settings)
    std::fprintf(stderr, "replay: --set %s\n", s.text().c_str());
  // Leaving the recording at --to is how a run that ends there ends (its last stop and wait
  // are not in the recording): said as such, and the replay is still exact up to --to.
  const vergence::robot::ReplayRobot* self = nullptr;
  bool left_before_to = false;
  const std::optional<double> to_s = opt.window.to_s;
  vergence::robot::ReplayRobot robot{
      std::move(log), [&console, &self, &left_before_to, to_s](const std::string& note) {
        if (to_s && self != nullptr && self->time_s() >= *to_s) {
          console.message(
              "replay: the run ends at --to %g s; what it asks at its end is "
              "answered by time (%s)",
              *to_s, note.c_str());
          return;
        }
        left_before_to = true;
        console.message("replay: %s", note.c_str());
      }};
  self = &robot;
  std::optional<record::Pacer> pacer;
  if (opt.realtime) {
    pacer.emplace(opt.window.from_s.value_or(0.0));
    robot.on_wait([&pacer](double t_s) { pacer->at(t_s); });
  }
  if (!a.quiet) {
    const double from_s = opt.window.from_s.value_or(0.0);
    in.progress = [&console, from_s](const app::Progress& p) {
      char line[120];
      std::snprintf(line, sizeof line, "replay: t = %6.1f s  %5.1fx real time  %2zu features%s",
                    p.sim_time_s, p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0,
                    p.features, p.sim_time_s < from_s ? "  (seeking --from)" : "");
      console.status(line);
    };
  }
  // --from: every sink (the outputs and the recording) sees the run from S on, and its
  // description and end.
  app::SinkGate gate;
  if (opt.window.from_s) {
    gate = [from_s = *opt.window.from_s](std::shared_ptr<vergence::topics::Sink> sink)
        -> std::shared_ptr<vergence::topics::Sink> {
      return std::make_shared<record::FromTimeGate>(
          std::move(sink), from_s,
          std::vector<std::string>{std::string{topic::kRunInfo}, std::string{topic::kRunSummary}});
    };
  }
  // The live view (docs/live.md), its time the recording's.
  std::shared_ptr<vergence::live::Server> live;
  if (!a.live.empty()) live = app::start_live_server(a.live, "replay", true);
  vergence::report::RunRecord run;
  try {
    run = app::run_pipeline(
        robot, in,
        [&recorder, &gate, &live](vergence::topics::Bus& bus) {
          if (recorder) bus.attach_queued(gate ? gate(recorder) : recorder, 4096);
          if (live) {
            std::shared_ptr<vergence::topics::Sink> sink =
                std::make_shared<vergence::live::LiveSink>(live);
            bus.attach_queued(gate ? gate(sink) : sink, 1024);
          }
        },
        gate);
  } catch (const std::exception& e) {
    console.end_status();
    throw app::job_error(file + ": the replay failed: " + e.what());
  }
  console.end_status();
  const bool exact = robot.exact() || (to_s && !left_before_to);
  vergence::report::ReplayInfo info;
  info.recording = file;
  info.from_s = opt.window.from_s;
  info.to_s = opt.window.to_s;
  info.realtime = opt.realtime;
  for (const auto& s : opt.settings)
    info.settings.push_back(s.text());
  info.exact = exact;
  run.replay = info;
  try {
    vergence::report::write_run_outputs(run, out);
  } catch (const std::exception& e) {
    throw app::job_error(e.what());
  }
  const vergence::report::Metrics m = vergence::report::compute_metrics(run);
  std::string window;
  if (opt.window.from_s || opt.window.to_s) {
    char w[96];
    std::snprintf(w, sizeof w, ", outputs from %.1f s to %.1f s", opt.window.from_s.value_or(0.0),
                  m.sim_time_s);
    window = w;
  }
  std::printf(
      "replay: %s: %.1f s replayed in %.1f s (%s%s); %llu features, %llu measurements, "
      "%llu fixation switches\n",
      in.scenario.name.c_str(), m.sim_time_s, m.wall_time_s,
      exact ? (to_s ? "every robot call up to --to answered as recorded"
                    : "every robot call answered as recorded")
            : "left the recording: answered by time from there",
      window.c_str(), static_cast<unsigned long long>(m.features_initialised),
      static_cast<unsigned long long>(m.measurements),
      static_cast<unsigned long long>(m.fixation_switches));
  std::printf("replay: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

// --- which replay --------------------------------------------------------------------------

void run_replay(const ReplayArgs& a, const ReplayOptions& opt) {
  // A cooperative-grid run's vehicles (replay_vehicles.hpp), or the active-vision robot.
  bool vehicles = false;
  try {
    vehicles = app::is_vehicle_recording(record::Reader{a.files.front()});
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  if (vehicles) {
    app::VehicleReplayArgs v;
    if (!a.live.empty()) v.live = app::start_live_server(a.live, "replay", true);
    v.window = opt.window;
    v.realtime = opt.realtime;
    v.settings = opt.settings;
    v.files = a.files;
    v.out = a.out;
    v.scenario = a.scenario;
    v.config_dir = a.config_dir;
    v.record = a.record;
    v.no_record = a.no_record;
    v.quiet = a.quiet;
    app::replay_vehicles(v);
    return;
  }
  if (a.files.size() != 1)
    throw app::usage_error("give one recording of the active-vision robot (" +
                           std::to_string(a.files.size()) +
                           " given); several are replayed together only for the vehicles of a "
                           "cooperative-grid run");
  run_vision_replay(a, a.files.front(), opt);
}

const vergence::app::CommandRegistration reg{
    "replay", [](CLI::App& top) {
      auto args = std::make_shared<ReplayArgs>();
      auto* c = top.add_subcommand(
          "replay",
          "Run the recorded run again from its recording (MCAP, docs/recording.md), with no "
          "robot and no emulator: the same outputs as `run`; identical with the same options");
      c->add_option("FILE", args->files,
                    "the recording (.mcap) of a `vergence run`; for a cooperative-grid run, a "
                    "vehicle's (OUT/vehicle-<name>.mcap), or both")
          ->required();
      c->add_option("--out", args->out, "output directory")->required();
      c->add_option("--scenario", args->scenario,
                    "a scenario (name under config/scenarios or a file) instead of the "
                    "recording's: how a change is tried on old data");
      c->add_option("--config", args->config_dir, "configuration directory")->capture_default_str();
      c->add_option("--record", args->record, "the replay's own recording (default OUT/run.mcap)");
      c->add_flag("--no-record", args->no_record, "no recording of the replay")
          ->excludes("--record");
      c->add_flag("--quiet", args->quiet, "no progress line");
      c->add_option("--live", args->live,
                    "[ADDR:]PORT: serve the replay live to Foxglove or Lichtblick (Foxglove "
                    "WebSocket protocol with the recording's time, docs/live.md), of 127.0.0.1 "
                    "unless an address is given; with --realtime, at the recorded pace");
      add_replay_options(c, *args);
      c->callback([args, c] { run_replay(*args, replay_options(*args, *c)); });
    }};

}  // namespace
