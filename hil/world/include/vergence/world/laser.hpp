// A 2D laser scanner: beams in a horizontal plane at the mount height, against the scene's
// surfaces that cross that plane (walls, box sides, buildings) and the moving objects at the
// scan time. Gaussian range noise; a beam without a return reports max_range_m.
#pragma once

#include "vergence/world/rig.hpp"
#include "vergence/world/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace vergence::world {

struct LaserOptions {
  double angle_min_rad = -1.5707963267948966;  // relative to the robot's heading, CCW positive
  double angle_max_rad = 1.5707963267948966;
  double resolution_rad = 0.008726646259971648;  // 0.5 degree
  double range_sigma_m = 0.01;
  double max_range_m = 30.0;
  double mount_height_m = 0.3;
  double mount_forward_m = 0.2;  // ahead of the robot's reference point
  std::uint64_t seed = 2;
};

struct SimScan {
  double time_s = 0.0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double max_range_m = 0.0;
  std::vector<float> ranges_m;
};

// A segment on the ground plane: (x, z) endpoints in W.
struct GroundSegment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// Where a quad crosses the horizontal plane y = height; empty when it does not.
std::vector<GroundSegment> slice(const Quad& q, double height_m);

class LaserScanner {
 public:
  // Keeps a reference to the scene, which must outlive the scanner.
  LaserScanner(const Scene& scene, LaserOptions options = {});
  SimScan scan(const GroundPose& robot, double t_s);
  // Ground truth for scoring: per mover of the scene (in its order), how many beams of a scan
  // from `robot` at t_s return from it first (no noise; what the laser can see of it).
  std::vector<int> returns_per_mover(const GroundPose& robot, double t_s) const;
  const LaserOptions& options() const { return options_; }
  int beams() const;

 private:
  // Each beam's nearest crossing of `segments` (max_range_m and -1 when none): range, index.
  template <typename Visit>
  void cast(const GroundPose& robot, const std::vector<GroundSegment>& segments, Visit visit) const;

  const Scene& scene_;
  LaserOptions options_;
  std::vector<GroundSegment> static_segments_;
  cv::RNG rng_;
};

}  // namespace vergence::world
