#include "vergence/sim/sim_sensors.hpp"

#include <cstdio>
#include <utility>

namespace vergence::sim {

SimScanSource::SimScanSource(const world::Scene& scene, const world::LaserOptions& laser,
                             TruePoseAt true_pose, SampleClock clock)
    : scanner_(scene, laser), true_pose_(std::move(true_pose)), clock_(clock) {}

std::optional<vision::LaserScan> SimScanSource::next() {
  const double t = next_time_s();
  if (t > clock_.end_s + 1e-9) return std::nullopt;
  ++n_;
  const world::SimScan s = scanner_.scan(true_pose_(t), t);
  vision::LaserScan out;
  out.time_s = s.time_s;
  out.angle_min_rad = s.angle_min_rad;
  out.angle_increment_rad = s.angle_increment_rad;
  out.max_range_m = s.max_range_m;
  out.ranges_m = s.ranges_m;
  return out;
}

std::string SimScanSource::describe() const {
  char b[160];
  std::snprintf(b, sizeof b, "simulated laser: %d beams, %.0f m, every %.3f s", scanner_.beams(),
                scanner_.options().max_range_m, clock_.period_s);
  return b;
}

SimGpsSource::SimGpsSource(const world::GpsOptions& gps, TruePoseAt true_pose, SampleClock clock)
    : options_(gps), receiver_(gps), true_pose_(std::move(true_pose)), clock_(clock) {}

std::optional<vision::GpsFix> SimGpsSource::next() {
  const double t = next_time_s();
  if (t > clock_.end_s + 1e-9) return std::nullopt;
  ++n_;
  const world::GroundPose p = true_pose_(t);
  const world::SimGpsFix f = receiver_.fix(t, p.x_m, p.z_m);
  return vision::GpsFix{f.time_s, f.x_m, f.z_m, f.sigma_m};
}

std::string SimGpsSource::describe() const {
  char b[200];
  std::snprintf(b, sizeof b, "simulated GPS: bias (%.1f, %.1f) m, noise sigma %.1f m, every %.2f s",
                options_.bias_offset_x_m, options_.bias_offset_z_m, options_.noise_sigma_m,
                clock_.period_s);
  return b;
}

grid::Pose2 to_grid_pose(const world::GroundPose& p) {
  return {p.z_m, p.x_m, grid::wrap_angle(p.heading_rad)};
}

world::GroundPose to_ground_pose(const grid::Pose2& p) {
  return {p.y, p.x, p.theta};
}

}  // namespace vergence::sim
