// The files of one grid vehicle's run, written from what it published (a sink of the typed
// stream, like the active-vision run's report::RunCollector): vehicle-<name>.json (its
// trajectory, its merges, how it ended) and its maps in map_server form — the local map, and
// after a merge the map received from the other vehicle, the merged map and the overlays before
// and after the merge. Field meanings: docs/run-outputs.md.
//
// It reads the vehicle's topics (vehicle_topics.hpp: /<name>/step, /<name>/merge,
// /<name>/local_map, /<name>/received_map, /<name>/merged_map, /<name>/summary); attach it inline
// (it keeps every step, so it must not drop any). The maps are written from their
// nav_msgs/OccupancyGrid cells, as map_saver writes them; the overlays are drawn from the same
// cells (occupied: above 60).
#pragma once

#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/coop/vehicle_topics.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::coop {

class VehicleOutputs : public topics::Sink {
 public:
  explicit VehicleOutputs(const std::string& vehicle_name);

  std::string name() const override;
  bool wants(std::string_view topic) const override;
  void receive(const topics::Message& message) override;

  // True once the vehicle's summary arrived (its run ended and published everything).
  bool complete() const;

  // Writes the files into `out_dir` (created if missing). `add_scores`, when given, adds what
  // only the run's ground truth knows (the simulation's scoring of the moving objects) to the
  // JSON before it is written. Throws std::runtime_error naming the file that cannot be written,
  // or when the summary never arrived.
  void write(const std::filesystem::path& out_dir,
             const std::function<void(nlohmann::json&)>& add_scores = {}) const;

 private:
  VehicleNames names_;
  std::string vehicle_;
  mutable std::mutex mutex_;
  std::vector<topics::VehicleStep> steps_;
  std::vector<topics::MergeStep> merges_;
  std::optional<topics::OccupancyGrid> local_map_, received_map_, merged_map_;
  std::optional<topics::VehicleSummary> summary_;
};

}  // namespace vergence::coop
