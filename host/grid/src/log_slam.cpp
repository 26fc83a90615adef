#include "vergence/grid/log_slam.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <utility>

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

// The GPS EKF along the scans: the fixes on the tangent plane, taken in time order as the scans
// pass them; started (heading from the motion) once the fixes have moved far enough.
class LogGps {
 public:
  LogGps(const LaserLog& log, const LogSlamOptions& options, LogSlamResult& out)
      : options_(options) {
    if (log.fixes.empty()) return;
    out.datum = options.datum.value_or(log.fixes.front().where);
    const LocalTangentPlane plane{*out.datum};
    for (const LogFix& f : log.fixes) {
      const Eigen::Vector3d enu = plane.to_enu(f.where);
      fixes_.push_back({f.t_s, {enu.x(), enu.y(), 0.0}, f.sigma_m});
      out.gps_fixes.push_back({f.t_s, {enu.x(), enu.y(), 0.0}});
    }
  }

  void step(double t_s, const Pose2& slam_pose, const Pose2& corrected, LogSlamResult& out) {
    if (fixes_.empty()) return;
    if (!ekf_) {
      try_start(t_s, slam_pose);
    } else {
      ekf_->predict_increment(corrected, std::max(0.0, t_s - last_t_));
    }
    last_t_ = t_s;
    for (; next_ < fixes_.size() && fixes_[next_].t_s <= t_s; ++next_)
      if (ekf_ && !ekf_->update_gps(fixes_[next_].pose.translation())) ++out.gps_fixes_gated;
    if (ekf_) out.gps_track.push_back({t_s, ekf_->pose()});
  }

 private:
  struct Fix {
    double t_s;
    Pose2 pose;
    double sigma_m;
  };

  void try_start(double t_s, const Pose2& slam_pose) {
    if (!start_) {
      // The first fix at or before this scan, and the scan-matched pose then.
      if (fixes_.front().t_s > t_s) return;
      start_ = std::pair{fixes_.front(), slam_pose};
      return;
    }
    // The latest fix up to now, once far enough from the first.
    std::size_t k = next_;
    while (k < fixes_.size() && fixes_[k].t_s <= t_s)
      ++k;
    if (k == 0) return;
    const Fix& now = fixes_[k - 1];
    const Eigen::Vector2d moved = now.pose.translation() - start_->first.pose.translation();
    const Eigen::Vector2d slam_moved = slam_pose.translation() - start_->second.translation();
    // Far enough on the scan-matched path (the fixes' own noise can fake a move of metres).
    if (slam_moved.norm() < options_.gps_start_distance_m || moved.norm() < 1.0) return;
    // The map frame's heading in the GPS frame, then the vehicle's.
    const double map_heading =
        std::atan2(moved.y(), moved.x()) - std::atan2(slam_moved.y(), slam_moved.x());
    const double heading = wrap_angle(map_heading + slam_pose.theta);
    const double sd_heading = std::min(1.0, 2.0 * now.sigma_m / moved.norm());
    GpsEkfOptions o = options_.gps;
    o.gps_sigma_m = now.sigma_m;
    const Eigen::Vector3d x0{now.pose.x, now.pose.y, heading};
    const Eigen::Vector3d sd0{now.sigma_m, now.sigma_m, sd_heading};
    ekf_.emplace(x0, sd0.cwiseAbs2().asDiagonal(), o);
    next_ = k;  // the fixes up to now went into the start
  }

  const LogSlamOptions& options_;
  std::vector<Fix> fixes_;
  std::optional<std::pair<Fix, Pose2>> start_;
  std::optional<GpsEkf> ekf_;
  std::size_t next_ = 0;
  double last_t_ = 0.0;
};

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
  LogGps gps{log, options, out};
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
    gps.step(s.t_s, pose, mapper.corrected_increment(), out);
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
