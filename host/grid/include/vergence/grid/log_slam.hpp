// The local SLAM of §II-A on a laser log (laser_log.hpp): maximum-likelihood scan matching of
// each scan against the map built so far, predicted by the log's odometry increment, then the
// scan inserted (a reading at the laser's maximum range is free space up to it, not an
// obstacle). `vergence grid slam` (docs/grid.md) writes what this returns.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vergence/grid/gps_ekf.hpp"
#include "vergence/grid/laser_log.hpp"
#include "vergence/grid/local_mapper.hpp"

namespace vergence::grid {

struct LogSlamOptions {
  // The mapper; its grid size is taken from the log (the odometry's extent and the laser's range
  // around it) when `auto_size`, its mount from the scans' own when they carry one.
  LocalMapperOptions mapper{};
  bool auto_size = true;
  double max_map_m = 600.0;  // the auto size's bound on a side
  // Called after each scan with its index and the count (a progress bar).
  std::function<void(std::size_t done, std::size_t total)> progress;
  // Asked between scans; true ends the run there, with what was built.
  std::function<bool()> stop_requested;
  // The GPS EKF of §II-B, when the log has fixes: its frame is the tangent plane (x east, y
  // north) at `datum`, by default the first fix. A log holds no compass: the EKF starts once the
  // scan-matched path has gone `gps_start_distance_m` from the first fix, at the latest fix, its
  // heading the direction of the fixes' motion less the path's over the same time (its SD 2σ
  // over the distance).
  std::optional<GeoPoint> datum;
  double gps_start_distance_m = 15.0;
  GpsEkfOptions gps{};
};

struct TimedPose {
  double t_s = 0.0;
  Pose2 pose{};
};

struct LogSlamResult {
  OccupancyGrid map;
  std::vector<TimedPose> trajectory;  // one per scan, the scan-matched pose, in the map frame
  std::vector<TimedPose> odometry;    // the odometry alone, from the same start
  // With GPS: the fixes on the tangent plane, and the EKF's pose per scan from its start on.
  std::optional<GeoPoint> datum;
  std::vector<TimedPose> gps_fixes;
  std::vector<TimedPose> gps_track;
  std::size_t gps_fixes_gated = 0;  // fixes the EKF's gate refused (NIS above gate_chi2)
  std::size_t scans = 0;
  std::size_t scans_without_odometry = 0;  // matched from the previous pose alone
  bool stopped = false;
};

// The grid for a log: resolution `mapper.resolution_m`, centred on the start, large enough for
// the odometry's extent plus the laser's range (at most 30 m counted) on every side, at most
// max_map_m on a side.
LocalMapperOptions sized_for(const LaserLog& log, LocalMapperOptions mapper, double max_map_m);

// Runs the SLAM over every scan of a checked log (check_laser_log).
LogSlamResult run_log_slam(const LaserLog& log, const LogSlamOptions& options = {});

// A planar path as a TUM trajectory: "t x y z qx qy qz qw" per pose, z = 0, the yaw as a
// rotation about Z, every number %.9f (evo and the TUM tools read it). Throws
// std::runtime_error naming the file when it cannot be written.
void save_tum(const std::vector<TimedPose>& path, const std::filesystem::path& file,
              const std::string& comment);

}  // namespace vergence::grid
