// `vergence replay` of a cooperative-grid run: each vehicle's recording (vehicle-<name>.mcap) run
// again alone, from what it read and what the other vehicle sent it (coop/vehicle_log.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vergence/grid/geodesy.hpp"
#include "vergence/live/server.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/replay_options.hpp"
#include "vergence/scenario/scenario.hpp"

namespace vergence::app {

struct VehicleReplayArgs {
  std::vector<std::string> files;  // one recording per vehicle (one or both of the scenario's)
  std::string out;
  std::string scenario;  // default: the recordings'
  std::string config_dir;
  std::string
      record;  // the replay's own recording (one vehicle only); default OUT/vehicle-<name>.mcap
  bool no_record = false;
  bool quiet = false;
  // --to ends each vehicle's replay there, as a run of that duration would have ended; --from
  // gates the new recording (and --realtime's pacing) to S on, the vehicle's files being the
  // whole run's (its maps and merge are where the whole run ended).
  record::ReplayWindow window;
  bool realtime = false;  // pace the scans to the recorded time, on the steady clock
  // Added to the recording's own (--set of its run) unless --scenario replaces the scenario.
  std::vector<scenario::Setting> settings;
  // The live view (docs/live.md), with the recording's time: each vehicle's replay in turn.
  std::shared_ptr<live::Server> live;
};

// The datum of /<name>/gps/fix into a vehicle recording's vergence.run metadata
// (datum_latitude_deg, datum_longitude_deg, datum_altitude_m; %.17g, exact).
void put_datum(record::Metadata& metadata, const grid::GeoPoint& datum);

// Whether the recording is a grid vehicle's (its "vergence.run" metadata says cooperative-grid).
bool is_vehicle_recording(const record::Reader& reader);

// Replays each file's vehicle into `out` (vehicle-<name>.json and its maps, and a new recording);
// with both vehicles of the scenario, also the run's metrics.json and report.html. Throws
// CommandError (usage: exit 2; the replay itself failing: exit 1).
void replay_vehicles(const VehicleReplayArgs& args);

}  // namespace vergence::app
