// The cooperative grid-mapping scenarios of `vergence run` (Li & Nashashibi 2012; issue #10):
// two vehicles with lasers, odometry and degraded GPS in an outdoor world, each building its
// local grid by ML scan matching, localising with the GPS EKF, and merging maps and moving
// objects with the other over DDS when they meet. A scenario file says `kind: cooperative-grid`:
//
//   kind: cooperative-grid
//   name: two-vehicles-campus
//   description: free text
//   world: ../worlds/campus.yaml      # relative to the scenario file
//   duration_s: 22                    # simulated time of the run
//   scan_period_s: 0.1                # laser scans (and odometry increments)
//   gps_period_s: 0.2                 # GPS fixes
//   exchange_period_s: 0.5            # one DDS exchange and one merging period
//   map_every: 2                      # the local map is published every this many periods
//   comm_range_m: 60                  # the vehicles "meet" below this GPS-estimated distance
//   generations_per_period: 10        # dynamic GA (§III-C): generations per period
//   merge_unknown_value: 0.25         # the paper objective's occupancy of A's unknown space
//   merge_objective: robust           # or paper (the default): grid/merge_objective.hpp
//   grid: {width_cells: 720, height_cells: 240, resolution_m: 0.25}
//   laser: {fov_deg: 270, resolution_deg: 0.5, max_range_m: 30, range_sigma_m: 0.02,
//           mount_forward_m: 1.5, mount_height_m: 0.5}
//   odometry: {slip_sigma: 0.03, heading_sigma_rad_per_m: 0.003}
//   slam: {prob_hit: 0.8, prob_miss: 0.45, occupied_threshold: 0.9, prior_sigma_xy_m: 0.1,
//          prior_sigma_theta_rad: 0.02}
//   detection: {radius_m: 20, match_m: 1.0,   # ground truth: movers within radius_m count
//               static_margin_cells: 2,       # no moving point next to a mapped obstacle,
//               static_after_s: 1.0}          # or with this, next to a cell that has given
//                                             # returns for 1 s (grid::MovingObjectDetector)
//   overtaking: {vehicle: a, from_s: 4, to_s: 12, pedestrian: pedestrian_hidden}
//   datum: {latitude_deg: 48.837, longitude_deg: 2.104, altitude_m: 120}  # the global frame's
//                                     # origin on WGS-84 (x east = the world's z, y north = x)
//   vehicles:                         # exactly two
//     - name: a
//       size: [1.8, 1.5, 4.5]          # width, height, length (m): what the other's laser sees
//       gps: {bias_x_m: 8, bias_z_m: 6, noise_sigma_m: 7}
//       trajectory: [{t_s, x_m, z_m, heading_rad}, ...]   # true path in W, piecewise linear
#pragma once

#include "vergence/common/nearest_names.hpp"
#include "vergence/grid/geodesy.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/world/scene.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vergence::coop {
class VehicleLog;
}  // namespace vergence::coop

namespace vergence::sim {

// A campus scenario file's errors are those of every scenario file of `vergence run`.
using scenario::ScenarioError;

struct CampusVehicle {
  std::string name;
  Eigen::Vector3d size_m{1.8, 1.5, 4.5};
  double gps_bias_x_m = 0.0;
  double gps_bias_z_m = 0.0;
  double gps_noise_sigma_m = 7.0;
  std::vector<world::TrajectoryPoint> trajectory;
  // The vehicle as a moving box of the world (what the other vehicle's laser sees).
  world::Mover as_mover() const;
};

struct CampusScenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  std::filesystem::path world;
  double duration_s = 20.0;
  double scan_period_s = 0.1;
  double gps_period_s = 0.2;
  double exchange_period_s = 0.5;
  int map_every = 2;
  double comm_range_m = 60.0;
  int generations_per_period = 10;
  double merge_unknown_value = 0.25;  // the objective's value of A's unknown space
  bool merge_robust = false;          // merge_objective: robust (true) or paper
  int grid_width_cells = 720;
  int grid_height_cells = 240;
  double grid_resolution_m = 0.25;
  double laser_fov_rad = 4.71238898038469;
  double laser_resolution_rad = 0.008726646259971648;
  double laser_max_range_m = 30.0;
  double laser_range_sigma_m = 0.02;
  double laser_mount_forward_m = 1.5;
  double laser_mount_height_m = 0.5;
  double slam_prob_hit = 0.8;  // inverse sensor model (occupancy_grid.hpp)
  double slam_prob_miss = 0.45;
  double slam_occupied_threshold = 0.9;  // cells above it are the matcher's obstacles
  double slam_prior_sigma_xy_m = 0.1;    // P(x | x̂, u) per scan
  double slam_prior_sigma_theta_rad = 0.02;
  double odometry_slip_sigma = 0.03;
  double odometry_heading_sigma_rad_per_m = 0.003;
  double detection_radius_m = 20.0;
  double detection_match_m = 1.0;
  int detection_static_margin_cells = 1;  // moving_objects.hpp: static_margin_cells
  double detection_static_after_s = 0.0;  // ... static_after_s (0: the paper's test alone)
  std::string overtaking_vehicle;
  double overtaking_from_s = 0.0;
  double overtaking_to_s = 0.0;
  std::string overtaking_pedestrian;
  // The global frame's origin on the Earth, for the GPS fixes as NavSatFix. By default about
  // where Li & Nashashibi's campus is (INRIA Rocquencourt); any point on the globe works.
  grid::GeoPoint datum{48.837, 2.104, 120.0};
  std::vector<CampusVehicle> vehicles;      // exactly two
  std::vector<scenario::Setting> settings;  // what --set changed from the file
  int world_line = 0;                       // 1-based lines of the cross-references, for errors
  int overtaking_pedestrian_line = 0;

  const CampusVehicle* find_vehicle(const std::string& name) const;
};

// Throws ScenarioError naming the file, the key and what is wrong. `settings` (--set KEY=VALUE
// of `vergence run` and `replay`: a key of the file, a map's dotted, "slam.prob_hit") replace
// the file's before it is read, and are checked as it is (scenario::read_scenario_text).
CampusScenario parse_campus_scenario(const std::string& yaml_text,
                                     const std::filesystem::path& file,
                                     const std::vector<scenario::Setting>& settings = {});
CampusScenario load_campus_scenario(const std::filesystem::path& file,
                                    const std::vector<scenario::Setting>& settings = {});
// The keys --set takes for a cooperative-grid scenario.
std::vector<std::string> campus_setting_keys();

// load_campus_scenario, then its cross-references checked before anything starts: the world
// file exists and is valid, and overtaking.pedestrian names one of its movers (a typo used to
// leave the overtaking metrics without their pedestrian). Returns the world's scene. Throws
// ScenarioError "FILE:LINE: KEY: 'bad' ... (nearest: ...)"; WorldError passes through.
world::Scene check_campus_references(const CampusScenario& sc);

}  // namespace vergence::sim

namespace vergence::sim {

// One vehicle of a cooperative-grid scenario, as its own process (`vergence run` spawns two).
struct CampusVehicleOptions {
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;  // vehicle-<name>.json, its maps and overlays go here
  std::uint32_t dds_domain = 0;
  std::string topic_prefix;      // DDS robot names are <prefix><vehicle name>
  double peer_timeout_s = 60.0;  // wall time to wait for the other vehicle
  bool progress = true;          // a line on stderr every few simulated seconds
  // Asked between scans (and while waiting for the other vehicle): true ends the run there,
  // and the outputs hold what was known ("interrupted": true in vehicle-<name>.json).
  std::function<bool()> stop_requested;
  // The typed stream the vehicle publishes onto (coop/vehicle_topics.hpp); none: nowhere.
  topics::Bus* bus = nullptr;
};

// Runs the vehicle through the scenario — coop::run_vehicle (the paper's pipeline) fed by the
// simulated laser and GPS of hil/world, odometry from the true path with slip noise, and the
// scenario's ground truth to score it — and writes its outputs; returns false when
// stop_requested ended it early. Throws ScenarioError, world::WorldError, coop::DdsError, or
// std::runtime_error when the other vehicle stops answering.
bool run_campus_vehicle(const CampusScenario& scenario, const std::string& vehicle,
                        const CampusVehicleOptions& options);

// A vehicle's recorded run (its vehicle-<name>.mcap, coop/vehicle_log.hpp) to replay.
struct CampusVehicleReplay {
  std::shared_ptr<const coop::VehicleLog> log;
  // The recorded run's DDS robot names of this vehicle and the other (the frames of the recorded
  // exchanges carry them).
  std::string robot;
  std::string other_robot;
  std::function<void(const std::string&)> note;  // what the replay left out, in words
  // Called with each scan's time before the vehicle takes it (--realtime paces the replay here).
  std::function<void(double t_s)> before_scan;
};

// The vehicle's run again from its recording: its inputs and the other vehicle's messages as
// recorded, no DDS, the ground truth from the scenario; the same outputs as run_campus_vehicle
// (options.dds_*, peer_timeout_s are not used). Same scenario, seed and code: the same results,
// bit for bit. Throws as run_campus_vehicle, and coop::VehicleLogError where the recording does
// not hold what the replay asks for.
bool replay_campus_vehicle(const CampusScenario& scenario, const std::string& vehicle,
                           const CampusVehicleOptions& options, const CampusVehicleReplay& replay);

// The run's outputs from the two vehicles' results in `out_dir`: metrics.json and report.html.
// `interrupted_by` names the signal that stopped the run early ("SIGINT", "SIGTERM"; empty: it
// ran to its end). Returns the metrics as JSON text.
std::string write_campus_outputs(const CampusScenario& scenario,
                                 const std::filesystem::path& out_dir, std::uint64_t seed,
                                 double wall_time_s, const std::string& interrupted_by = {});

// The summary of a run over several seeds (`vergence run --seeds`), each seed's outputs in
// out_dir/seed-<n>: out_dir/metrics.json (each seed's merge and moving-object numbers, their
// means, how many merges ended within two cells and 1°) and out_dir/report.html. Returns the
// metrics as JSON text.
std::string write_campus_seeds_summary(const CampusScenario& scenario,
                                       const std::filesystem::path& out_dir,
                                       const std::vector<std::uint64_t>& seeds, double wall_time_s);

}  // namespace vergence::sim
