// `vergence replay FILE.mcap --out DIR`: the recorded run again, with no robot and no emulator.
// The recording's robot calls and frames stand in for the robot (robot::ReplayRobot); the
// scenario, seed and length are the recording's own (its "vergence.run" metadata) unless given.
// Same code, same options: the same estimate, bit for bit, and the same outputs as `run`
// (metrics.json, the TUM files, map.yaml, report.html, and a new recording). A changed scenario
// (--scenario) is how a change is tried on old data: the replay says where it left the
// recording and goes on from the recorded frames.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "replay_vehicles.hpp"
#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/recorder.hpp"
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
  std::vector<std::string> files;
  std::string file;
  std::string out;
  std::string scenario;  // default: the recording's
  std::string config_dir = VERGENCE_CONFIG_DIR;
  std::string record;
  bool no_record = false;
  bool quiet = false;
};

std::string metadata_value(const record::Reader& r, const std::string& key) {
  for (const auto& m : r.metadata())
    if (m.name == "vergence.run")
      if (const auto it = m.metadata.find(key); it != m.metadata.end()) return it->second;
  return {};
}

void run_replay(ReplayArgs a) {
  // A cooperative-grid run's vehicles (replay_vehicles.hpp), or the active-vision robot.
  bool vehicles = false;
  try {
    vehicles = app::is_vehicle_recording(record::Reader{a.files.front()});
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  if (vehicles) {
    app::VehicleReplayArgs v;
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
  a.file = a.files.front();
  auto& console = app::Console::err();
  // The recording: what the robot answered, and what the run was.
  std::unique_ptr<record::Reader> reader;
  vergence::robot::PortLog log;
  std::string recorded_scenario;
  try {
    reader = std::make_unique<record::Reader>(a.file);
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
                      a.file.c_str(), static_cast<unsigned long long>(n), t.c_str(),
                      stats.first_error.at(t).c_str());
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  if (log.calls.empty())
    throw app::usage_error(a.file +
                           ": no robot calls (/robot/port) to replay: not a recording of `vergence "
                           "run`, or one made before recordings held them");
  std::string scenario_file = a.scenario;
  if (scenario_file.empty()) scenario_file = metadata_value(*reader, "scenario");
  if (scenario_file.empty()) scenario_file = recorded_scenario;
  if (scenario_file.empty())
    throw app::usage_error(a.file + ": names no scenario; give one with --scenario");
  const std::string seed_text = metadata_value(*reader, "seed");
  const std::string max_time_text = metadata_value(*reader, "max_sim_time_s");
  const std::string head_file = metadata_value(*reader, "head_geometry");

  app::PipelineInputs in;
  try {
    const auto checked = vergence::scenario::load_checked_scenario(
        vergence::scenario::resolve_scenario(scenario_file, a.config_dir));
    in.scenario = checked.scenario;
    in.plan = checked.plan;
    in.landmarks = checked.landmarks;
    in.head = vergence::vision::load_head_model(head_file.empty() || !a.scenario.empty()
                                                    ? checked.scenario.head_geometry.string()
                                                    : head_file);
    if (!seed_text.empty()) in.seed = std::stoull(seed_text);
    if (!max_time_text.empty() && a.scenario.empty())
      in.scenario.max_sim_time_s = std::stod(max_time_text);
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  const std::string out = a.out;
  std::shared_ptr<record::Recorder> recorder;
  try {
    std::filesystem::create_directories(out);
    if (!a.no_record)
      recorder = std::make_shared<record::Recorder>(a.record.empty()
                                                        ? std::filesystem::path{out} / "run.mcap"
                                                        : std::filesystem::path{a.record});
  } catch (const std::exception& e) {
    throw app::usage_error(std::string{"--out/--record: "} + e.what());
  }
  std::fprintf(stderr, "replay: %s: %zu robot calls, %zu stereo frames, scenario %s (seed %llu)\n",
               a.file.c_str(), log.calls.size(), log.left.size(), in.scenario.name.c_str(),
               static_cast<unsigned long long>(in.seed));
  vergence::robot::ReplayRobot robot{std::move(log), [&console](const std::string& note) {
                                       console.message("replay: %s", note.c_str());
                                     }};
  if (!a.quiet) {
    in.progress = [&console](const app::Progress& p) {
      char line[120];
      std::snprintf(line, sizeof line, "replay: t = %6.1f s  %5.1fx real time  %2zu features",
                    p.sim_time_s, p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0,
                    p.features);
      console.status(line);
    };
  }
  vergence::report::RunRecord run;
  try {
    run = app::run_pipeline(robot, in, [&recorder](vergence::topics::Bus& bus) {
      if (recorder) bus.attach_queued(recorder, 4096);
    });
  } catch (const std::exception& e) {
    console.end_status();
    throw app::job_error(a.file + ": the replay failed: " + e.what());
  }
  console.end_status();
  try {
    vergence::report::write_run_outputs(run, out);
  } catch (const std::exception& e) {
    throw app::job_error(e.what());
  }
  const vergence::report::Metrics m = vergence::report::compute_metrics(run);
  std::printf(
      "replay: %s: %.1f s replayed in %.1f s (%s); %llu features, %llu measurements, "
      "%llu fixation switches\n",
      in.scenario.name.c_str(), m.sim_time_s, m.wall_time_s,
      robot.exact() ? "every robot call answered as recorded"
                    : "left the recording: answered by time from there",
      static_cast<unsigned long long>(m.features_initialised),
      static_cast<unsigned long long>(m.measurements),
      static_cast<unsigned long long>(m.fixation_switches));
  std::printf("replay: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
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
      c->callback([args] { run_replay(*args); });
    }};

}  // namespace
