#include "vergence/grid/log_slam.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace vergence::grid {
namespace {

LaserScan grid_scan(const LogScan& s) {
  LaserScan g;
  g.angle_min_rad = s.angle_min_rad;
  g.angle_increment_rad = s.angle_increment_rad;
  g.range_min_m = 0.05;
  // A reading at the maximum range is no return (LaserScan::is_return: r < range_max), which the
  // sensor model clears up to the range: free space, not an obstacle at the range.
  g.range_max_m = s.max_range_m;
  g.ranges_m = s.ranges_m;
  return g;
}

}  // namespace

LocalMapperOptions sized_for(const LaserLog& log, LocalMapperOptions mapper, double max_map_m) {
  std::optional<Pose2> start;
  double half = 0.0;
  double range = 0.0;
  for (const LogScan& s : log.scans) {
    range = std::max(range, std::min(s.max_range_m, 30.0));
    const std::optional<Pose2> o = odometry_at(log, s);
    if (!o) continue;
    if (!start) start = *o;
    const Pose2 rel = start->between(*o);
    half = std::max({half, std::abs(rel.x), std::abs(rel.y)});
  }
  // The odometry drifts: a quarter more room than its own extent, and the laser's reach.
  const double side = std::min(2.0 * (1.25 * half + range + 5.0), max_map_m);
  const int cells = std::max(16, static_cast<int>(std::ceil(side / mapper.resolution_m)));
  mapper.width_cells = cells;
  mapper.height_cells = cells;
  return mapper;
}

LogSlamResult run_log_slam(const LaserLog& log, const LogSlamOptions& options) {
  LocalMapperOptions mo = options.mapper;
  if (options.auto_size) mo = sized_for(log, mo, options.max_map_m);
  // A log's map is large: the likelihood field is updated around each scan, not rebuilt.
  if (!(mo.matcher.saturation_sigmas > 0.0)) mo.matcher.saturation_sigmas = 5.0;
  if (!log.scans.empty()) mo.sensor_in_vehicle = log.scans.front().laser_in_robot;
  LocalMapper mapper{mo};
  LogSlamResult out;
  std::optional<Pose2> first_odometry;
  std::optional<Pose2> last_odometry;
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    if (options.stop_requested && options.stop_requested()) {
      out.stopped = true;
      break;
    }
    const LogScan& s = log.scans[i];
    const std::optional<Pose2> o = odometry_at(log, s);
    Pose2 increment{};
    if (o && last_odometry) {
      increment = last_odometry->between(*o);
    } else if (!o) {
      ++out.scans_without_odometry;
    }
    if (o) {
      if (!first_odometry) first_odometry = *o;
      last_odometry = *o;
      out.odometry.push_back({s.t_s, first_odometry->between(*o)});
    }
    const Pose2 pose = mapper.add_scan(grid_scan(s), increment);
    out.trajectory.push_back({s.t_s, pose});
    ++out.scans;
    if (options.progress) options.progress(i + 1, log.scans.size());
  }
  out.map = mapper.map();
  return out;
}

void save_tum(const std::vector<TimedPose>& path, const std::filesystem::path& file,
              const std::string& comment) {
  std::ofstream out{file};
  if (!out) throw std::runtime_error{file.string() + ": cannot be written"};
  out << "# " << comment << "\n# t x y z qx qy qz qw\n";
  char line[160];
  for (const TimedPose& p : path) {
    std::snprintf(line, sizeof line, "%.9f %.9f %.9f 0 0 0 %.9f %.9f\n", p.t_s, p.pose.x, p.pose.y,
                  std::sin(0.5 * p.pose.theta), std::cos(0.5 * p.pose.theta));
    out << line;
  }
  if (!out) throw std::runtime_error{file.string() + ": writing it failed"};
}

}  // namespace vergence::grid
