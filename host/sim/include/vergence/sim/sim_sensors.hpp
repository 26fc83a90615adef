// The seam between the simulated world and the host's sensor interfaces for the grid-mapping
// scenarios (issue #8): hil/world's LaserScanner and GpsReceiver exposed as vision::ScanSource and
// vision::GpsSource, sampled at the simulated vehicle's true pose. hil never includes host, so the
// adapters live with the code that wires both, host/sim (as the camera adapter does).
//
// Frames: W's ground plane is (x left, z forward), heading from +z towards +x; the grid library's
// 2D frame is ROS's (X forward, Y left, θ counter-clockwise). X = z, Y = x, θ = heading, and a
// laser beam angle (counter-clockwise from the sensor's forward axis) is the same in both.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"
#include "vergence/grid/pose2.hpp"
#include "vergence/vision/sources.hpp"
#include "vergence/world/gps.hpp"
#include "vergence/world/laser.hpp"
#include "vergence/world/rig.hpp"

#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace vergence::sim {

// The simulated vehicle's true ground pose at a time (the scenario's trajectory).
using TruePoseAt = std::function<world::GroundPose(double t_s)>;

// Samples at t0, t0 + period, ... up to and including end_s; nullopt after that.
struct SampleClock {
  double t0_s = 0.0;
  double period_s = 0.1;
  double end_s = std::numeric_limits<double>::infinity();
};

class SimScanSource final : public vision::ScanSource {
 public:
  // Keeps references to the scene, which must outlive the source.
  SimScanSource(const world::Scene& scene, const world::LaserOptions& laser, TruePoseAt true_pose,
                SampleClock clock);
  std::optional<vision::LaserScan> next() override;
  std::string describe() const override;
  // Time of the scan the next call returns.
  double next_time_s() const { return clock_.t0_s + static_cast<double>(n_) * clock_.period_s; }

 private:
  world::LaserScanner scanner_;
  TruePoseAt true_pose_;
  SampleClock clock_;
  long n_ = 0;
};

class SimGpsSource final : public vision::GpsSource {
 public:
  SimGpsSource(const world::GpsOptions& gps, TruePoseAt true_pose, SampleClock clock);
  std::optional<vision::GpsFix> next() override;
  std::string describe() const override;
  double next_time_s() const { return clock_.t0_s + static_cast<double>(n_) * clock_.period_s; }

 private:
  world::GpsOptions options_;
  world::GpsReceiver receiver_;
  TruePoseAt true_pose_;
  SampleClock clock_;
  long n_ = 0;
};

// W ground pose <-> the grid library's 2D pose (X = z, Y = x, θ = heading).
grid::Pose2 to_grid_pose(const world::GroundPose& p);
world::GroundPose to_ground_pose(const grid::Pose2& p);
// (A scan and a fix as the grid library's: coop::to_grid_scan and coop::to_grid_xy.)

}  // namespace vergence::sim
