// One vehicle of the cooperative grid mapping of Li & Nashashibi 2012, the paper's pipeline
// fed through interfaces only: laser scans (vision::ScanSource), GPS fixes (vision::GpsSource)
// and wheel odometry (OdometrySource) in, the DDS exchange with the other vehicle (CoopNode)
// beside it. ML scan matching into the local grid (§II-A); the GPS EKF on the corrected odometry
// (§II-B); every exchange period its grid, poses and moving objects published, the other's of
// the same time awaited (so two vehicles advance in lockstep and a simulated run is
// deterministic) and, when the other is in range, a few generations of the dynamic GA (§III-C)
// and the fusion of the moving objects (§IV). No hil type: the simulation (host/sim) supplies
// the sources and the ground truth, a vehicle would supply its drivers.
//
// Frames: the grid library's (X forward, Y left, θ counter-clockwise); the local map frame is the
// vehicle's start pose; the global frame is the GPS's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vergence/grid/geodesy.hpp"
#include "vergence/grid/local_mapper.hpp"
#include "vergence/grid/moving_objects.hpp"
#include "vergence/grid/pose2.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/vision/sources.hpp"

namespace vergence::coop {

class PeerLink;

struct VehicleOptions {
  std::string name;                   // this vehicle; its DDS robot name is topic_prefix + name
  std::string other_name;             // the vehicle it exchanges with
  double duration_s = 20.0;           // the run's planned length (the sources end there)
  double scan_period_s = 0.1;         // laser scans and odometry increments
  double exchange_period_s = 0.5;     // one DDS exchange and one merging period
  int map_every = 2;                  // the local map is published every this many periods
  double comm_range_m = 60.0;         // the vehicles "meet" below this GPS-estimated distance
  int generations_per_period = 10;    // dynamic GA (§III-C): generations per period
  double merge_unknown_value = 0.25;  // the objective's occupancy of the reference's unknown space
  bool merge_robust = false;          // grid::MergeObjectiveKind::robust instead of the paper's
  grid::LocalMapperOptions mapper;    // grid, sensor model, matcher, the laser's mount
  double laser_height_m = 0.0;        // the mount's height above base_link (/tf_static)
  grid::MovingObjectOptions detection;
  // This vehicle's footprint (length along its heading, width), centred on its pose: the
  // other's objects on it are this vehicle, seen by the other, and are not fused. Zero: none.
  Eigen::Vector2d footprint_m{0.0, 0.0};
  double gps_sigma_m = 7.0;  // the EKF's GPS SD, and its start SD in X and Y
  // The global frame's origin on the Earth (x east, y north): where /<name>/gps/fix's latitudes
  // and longitudes are measured from.
  grid::GeoPoint datum{};

  std::uint32_t dds_domain = 0;
  std::string topic_prefix;
  double peer_timeout_s = 60.0;  // wall time to wait for the other vehicle
  bool progress = true;          // a line on stderr every few seconds of run time
  // Asked between scans (and while waiting for the other vehicle): true ends the run there,
  // and what it published holds what was known (its summary says "interrupted").
  std::function<bool()> stop_requested;
  // Where the vehicle publishes what it sees and estimates (vehicle_topics.hpp, docs/topics.md;
  // none: nowhere): every scan its laser scan, its step (truth, local and global poses) and
  // scan-matched pose; every exchange period its GPS-EKF pose, its moving objects (and the fused
  // ones), /tf, its merge when it merged, and in a map period its local grid; at the end its
  // local, received and merged grids and its summary. Its files are a sink of this
  // (vehicle_outputs.hpp).
  topics::Bus* bus = nullptr;
};

// The vehicle's wheel odometry and its heading sensor.
class OdometrySource {
 public:
  virtual ~OdometrySource() = default;
  // A compass-grade heading in the global frame at the start (the EKF's initial heading).
  // Asked once, before the first increment.
  virtual double initial_heading_rad() = 0;
  // The motion since the previous scan (the start, for the first), in the vehicle's frame at
  // that scan, up to the scan of time t_s.
  virtual grid::Pose2 increment_to(double t_s) = 0;
};

// The ground truth a run is scored against (a simulation has it; so would a surveyed run).
class VehicleTruth {
 public:
  virtual ~VehicleTruth() = default;
  virtual grid::Pose2 pose_at(double t_s) const = 0;  // this vehicle, global frame
  virtual grid::Pose2 other_start() const = 0;        // the other vehicle's start, global
  // Every exchange period: this vehicle's moving objects and the fused ones (in its local map
  // frame), and its true pose in that frame.
  virtual void score_objects(double t_s, const std::vector<grid::MovingObject>& own,
                             const std::vector<grid::MovingObject>& fused,
                             const grid::Pose2& truth_in_map) = 0;
};

// Runs the vehicle until its scan source ends (or stop_requested), publishing onto options.bus;
// its summary is the last message. Returns false when stop_requested ended it early. Throws
// coop::DdsError, or std::runtime_error when the other vehicle does not appear or stops answering.
bool run_vehicle(const VehicleOptions& options, vision::ScanSource& scans, vision::GpsSource& gps,
                 OdometrySource& odometry, VehicleTruth& truth);
// The same with the link to the other vehicle given (a replay's: vehicle_log.hpp); the options'
// DDS fields are not used. Every input read and every exchange taken is published
// (/<name>/input, /<name>/peer_exchange) for a recording to be replayed from.
bool run_vehicle(const VehicleOptions& options, vision::ScanSource& scans, vision::GpsSource& gps,
                 OdometrySource& odometry, VehicleTruth& truth, PeerLink& link);

// A scan from a ScanSource as the grid library's LaserScan (same beams; no return at or beyond
// max_range_m).
grid::LaserScan to_grid_scan(const vision::LaserScan& scan);
// A GPS fix (W's ground plane: x left, z forward) as a position in the grid library's global
// frame (X = z, Y = x).
Eigen::Vector2d to_grid_xy(const vision::GpsFix& fix);

}  // namespace vergence::coop
