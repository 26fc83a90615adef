// `vergence replay` of a cooperative-grid run's vehicle recordings (replay_vehicles.hpp).
#include "replay_vehicles.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/live/live_sink.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/record/stream_reader.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/topics/bus.hpp"

#if VERGENCE_WITH_SIM
#include "vergence/coop/vehicle_log.hpp"
#include "vergence/sim/campus.hpp"
#endif

namespace vergence::app {
namespace {

const record::Metadata* run_metadata(const record::Reader& r) {
  for (const auto& m : r.metadata())
    if (m.name == "vergence.run") return &m.metadata;
  return nullptr;
}

std::string value(const record::Metadata* m, const std::string& key) {
  if (m == nullptr) return {};
  const auto it = m->find(key);
  return it == m->end() ? std::string{} : it->second;
}

}  // namespace

void put_datum(record::Metadata& metadata, const grid::GeoPoint& datum) {
  const auto exact = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return std::string{text};
  };
  metadata["datum_latitude_deg"] = exact(datum.latitude_deg);
  metadata["datum_longitude_deg"] = exact(datum.longitude_deg);
  metadata["datum_altitude_m"] = exact(datum.altitude_m);
}

bool is_vehicle_recording(const record::Reader& reader) {
  return value(run_metadata(reader), "kind") == "cooperative-grid";
}

#if VERGENCE_WITH_SIM
namespace {

// One vehicle's recording, read.
struct Recorded {
  std::string file;
  std::string vehicle, robot, other_robot, scenario;
  std::uint64_t seed = 1;
  std::shared_ptr<coop::VehicleLog> log;
  record::Metadata metadata;
};

Recorded read_vehicle(const std::string& file, Console& console) {
  Recorded r;
  r.file = file;
  const record::Reader reader{file};
  if (!reader.recovery().indexed) console.message("replay: %s", reader.recovery().summary.c_str());
  const record::Metadata* m = run_metadata(reader);
  if (value(m, "kind") != "cooperative-grid")
    throw usage_error(file + ": not the recording of a grid vehicle (its vergence.run metadata " +
                      "says no kind: cooperative-grid)");
  r.metadata = *m;
  r.vehicle = value(m, "vehicle");
  r.robot = value(m, "robot");
  r.other_robot = value(m, "other_robot");
  r.scenario = value(m, "scenario");
  if (r.vehicle.empty() || r.robot.empty() || r.other_robot.empty())
    throw usage_error(file + ": its vergence.run metadata names no vehicle or robot names");
  try {
    const std::string seed = value(m, "seed");
    if (!seed.empty()) r.seed = std::stoull(seed);
  } catch (const std::exception&) {
    throw usage_error(file + ": vergence.run metadata: seed '" + value(m, "seed") +
                      "' is not a number");
  }
  r.log = std::make_shared<coop::VehicleLog>(r.vehicle);
  record::ReadFilter f;
  f.topics = {"/" + r.vehicle + "/input", "/" + r.vehicle + "/peer_exchange"};
  const record::StreamReadStats stats =
      record::read_stream(reader, f, [&r](const topics::Message& msg) { r.log->add(msg); });
  for (const auto& [t, n] : stats.undecodable)
    console.message("replay: %s: skipped %llu messages of %s that do not decode (first: %s)",
                    file.c_str(), static_cast<unsigned long long>(n), t.c_str(),
                    stats.first_error.at(t).c_str());
  if (r.log->scans() == 0)
    throw usage_error(file + ": no inputs of vehicle " + r.vehicle + " (/" + r.vehicle +
                      "/input) to replay: a recording made before vehicles recorded them, or " +
                      "one cut before its first scan");
  return r;
}

}  // namespace

void replay_vehicles(const VehicleReplayArgs& a) {
  auto& console = Console::err();
  if (!a.record.empty() && a.files.size() > 1)
    throw usage_error(
        "--record names one file: give it with one recording, or leave it out " +
        std::string{"(each vehicle's replay is recorded as OUT/vehicle-<name>.mcap)"});
  std::vector<Recorded> recorded;
  std::set<std::string> vehicles;
  for (const auto& f : a.files) {
    try {
      recorded.push_back(read_vehicle(f, console));
    } catch (const CommandError&) {
      throw;
    } catch (const std::exception& e) {
      throw usage_error(e.what());
    }
    if (!vehicles.insert(recorded.back().vehicle).second)
      throw usage_error(f + ": a second recording of vehicle " + recorded.back().vehicle);
  }
  const std::string scenario_name = a.scenario.empty() ? recorded.front().scenario : a.scenario;
  if (scenario_name.empty())
    throw usage_error(a.files.front() + ": names no scenario; give one with --scenario");
  // The options the run had (its own --set, with its scenario), then the ones given here.
  std::vector<scenario::Setting> settings;
  sim::CampusScenario sc;
  try {
    if (a.scenario.empty())
      settings = scenario::parse_settings_text(value(&recorded.front().metadata, "set"));
    settings.insert(settings.end(), a.settings.begin(), a.settings.end());
    sc = sim::load_campus_scenario(scenario::resolve_scenario(scenario_name, a.config_dir),
                                   settings);
    (void)sim::check_campus_references(sc);
  } catch (const std::exception& e) {
    throw usage_error(e.what());
  }
  for (const auto& r : recorded) {
    if (sc.find_vehicle(r.vehicle) == nullptr)
      throw usage_error(r.file + ": vehicle " + r.vehicle + " is not one of scenario " + sc.name);
    try {
      record::check_window(a.window, r.log->end_s());
    } catch (const std::invalid_argument& e) {
      throw usage_error(r.file + ": " + e.what());
    }
  }
  // --to: each vehicle's sources end there, as a simulated run of that duration's do.
  if (a.window.to_s) sc.duration_s = *a.window.to_s;
  for (const auto& s : a.settings)
    console.message("replay: --set %s", s.text().c_str());
  try {
    std::filesystem::create_directories(a.out);
  } catch (const std::exception& e) {
    throw usage_error("--out " + a.out + ": " + e.what());
  }
  const auto wall_start = std::chrono::steady_clock::now();
  for (const auto& r : recorded) {
    std::fprintf(stderr,
                 "replay: %s: vehicle %s of %s (seed %llu): %zu scans, %zu GPS fixes, %zu "
                 "exchanges with %s\n",
                 r.file.c_str(), r.vehicle.c_str(), sc.name.c_str(),
                 static_cast<unsigned long long>(r.seed), r.log->scans(), r.log->fixes(),
                 r.log->exchanges(), r.other_robot.c_str());
    topics::Bus bus;
    std::shared_ptr<record::Recorder> recorder;
    if (!a.no_record) {
      const std::filesystem::path file =
          a.record.empty() ? std::filesystem::path{a.out} / ("vehicle-" + r.vehicle + ".mcap")
                           : std::filesystem::path{a.record};
      if (std::filesystem::exists(file) &&
          std::filesystem::equivalent(file, std::filesystem::path{r.file}))
        throw usage_error(file.string() + ": the replay would write its recording over the one " +
                          "it reads; give another --out or --record");
      try {
        recorder = std::make_shared<record::Recorder>(file);
        record::Metadata m = r.metadata;
        m["replay_of"] = std::filesystem::absolute(r.file).string();
        if (!a.scenario.empty()) m["scenario"] = scenario_name;
        put_datum(m, sc.datum);  // this replay's fixes are on this scenario's datum
        m.erase("set");
        if (!settings.empty()) m["set"] = scenario::settings_text(settings);
        const auto seconds = [](double t_s) {
          char text[32];
          std::snprintf(text, sizeof text, "%.17g", t_s);
          return std::string{text};
        };
        if (a.window.from_s) m["from_s"] = seconds(*a.window.from_s);
        if (a.window.to_s) m["to_s"] = seconds(*a.window.to_s);
        recorder->add_metadata("vergence.run", m);
      } catch (const std::exception& e) {
        throw usage_error(std::string{"--out/--record: "} + e.what());
      }
      if (a.window.from_s)
        bus.attach_queued(std::make_shared<record::FromTimeGate>(recorder, *a.window.from_s), 4096);
      else
        bus.attach_queued(recorder, 4096);
    }
    // The live view: a sink of its own for each vehicle, whose time starts again at its start.
    if (a.live) bus.attach_queued(std::make_shared<live::LiveSink>(a.live), 1024);
    sim::CampusVehicleOptions o;
    o.seed = r.seed;
    o.out_dir = a.out;
    o.progress = !a.quiet;
    o.bus = &bus;
    sim::CampusVehicleReplay rp;
    rp.log = r.log;
    rp.robot = r.robot;
    rp.other_robot = r.other_robot;
    rp.note = [&console](const std::string& note) { console.message("replay: %s", note.c_str()); };
    std::optional<record::Pacer> pacer;
    if (a.realtime) {
      pacer.emplace(a.window.from_s.value_or(0.0));
      rp.before_scan = [&pacer](double t_s) { pacer->at(t_s); };
    }
    try {
      sim::replay_campus_vehicle(sc, r.vehicle, o, rp);
    } catch (const std::exception& e) {
      bus.close();
      throw job_error(r.file + ": the replay of vehicle " + r.vehicle + " failed: " + e.what());
    }
    bus.close();
    for (const auto& st : bus.stats())
      if (st.dropped > 0 || !st.error.empty())
        console.message("replay: sink %s: %llu messages dropped%s%s", st.name.c_str(),
                        static_cast<unsigned long long>(st.dropped), st.error.empty() ? "" : ", ",
                        st.error.c_str());
    std::printf("replay: vehicle %s: outputs in %s (vehicle-%s.json)\n", r.vehicle.c_str(),
                a.out.c_str(), r.vehicle.c_str());
  }
  if (recorded.size() < sc.vehicles.size()) {
    std::printf("replay: metrics.json and report.html need both vehicles: give both recordings\n");
    return;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  try {
    sim::write_campus_outputs(sc, a.out, recorded.front().seed, wall);
  } catch (const std::exception& e) {
    throw job_error(e.what());
  }
  std::printf("replay: %s: outputs in %s (report: %s/report.html)\n", sc.name.c_str(),
              a.out.c_str(), a.out.c_str());
}
#else
void replay_vehicles(const VehicleReplayArgs& a) {
  throw CommandError{"this vergence was built without the simulator (-DVERGENCE_WITH_SIM=OFF): " +
                         a.files.front() + " is a grid vehicle's recording, replayed with the " +
                         "scenario's ground truth from the simulator",
                     2};
}
#endif

}  // namespace vergence::app
