// A small planar world of wall segments and a laser ray caster, to make synthetic scans and maps
// for the tests and the benchmark of this library. (The full 3D world and its laser simulator
// are hil/world; this stays 2D and self-contained.)
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <random>
#include <vector>

namespace vergence::grid {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

struct LaserSpec {
  int beams = 361;
  double angle_min_rad = -3.14159265358979;
  double angle_max_rad = 3.14159265358979;
  double range_min_m = 0.1;
  double range_max_m = 30.0;
  double range_sigma_m = 0.0;  // Gaussian range noise
};

// A closed box (rectangle) as four segments.
std::vector<Segment> box_segments(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size,
                                  double yaw_rad = 0.0);

class World2D {
 public:
  void add_segment(const Segment& s) { segments_.push_back(s); }
  void add_box(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size,
               double yaw_rad = 0.0);
  const std::vector<Segment>& segments() const { return segments_; }

  // The range of the first segment hit along the ray (or +inf), the world's and `extra`'s.
  double cast(const Eigen::Vector2d& from, const Eigen::Vector2d& unit_dir, double max_range_m,
              const std::vector<Segment>& extra = {}) const;
  LaserScan scan(const Pose2& sensor_pose, const LaserSpec& spec, std::mt19937_64* noise = nullptr,
                 const std::vector<Segment>& extra = {}) const;

 private:
  std::vector<Segment> segments_;
};

// A block world: a square of side size_m centred on the origin with boundary walls, and
// `buildings` random boxes (2–10 m sides, random headings) away from a clear cross-shaped road
// through the centre, where vehicles drive.
World2D make_block_world(std::uint64_t seed, double size_m = 90.0, int buildings = 25);

// A map made by ray-casting scans of `world` from each of `poses` (ground truth, world frame)
// into a grid of width × height cells centred on `centre` (world frame), optionally with movers;
// with pose_sigma_*, each scan is inserted at its pose off by that much (Gaussian, per scan).
OccupancyGrid render_map(const World2D& world, const std::vector<Pose2>& poses,
                         const LaserSpec& spec, int width, int height, double resolution_m,
                         const Pose2& map_origin, std::uint64_t seed = 1,
                         const std::vector<std::vector<Segment>>& movers_per_pose = {},
                         double pose_sigma_m = 0.0, double pose_sigma_rad = 0.0);

}  // namespace vergence::grid

namespace vergence::grid {

// Two vehicles' maps of one block world, for merging tests and the benchmark.
struct MergeCaseOptions {
  int width_cells = 400;
  int height_cells = 400;
  double resolution_m = 0.25;
  bool partial_overlap = false;  // A drives the west half of the roads, B the east half
  int movers = 0;                // pedestrians on the roads seen by B only
  double pose_step_m = 2.0;
  LaserSpec laser{};
  // Inconsistency between the two maps (issue 19), as two vehicles' maps disagree:
  // - this share of one map's wall cells (p > 0.6) is made unknown, in contiguous runs along the
  //   walls (1.5-6 m each) as an occlusion or another viewpoint leaves them, with the cells
  //   beside them; the map is A unless `missing_walls_in_b`;
  double missing_wall_fraction = 0.0;
  bool missing_walls_in_b = false;
  // - this many object-sized boxes (0.5-2 m sides: parked cars, people) stand still beside B's
  //   path, where A's map is free: B sees them at every pose, A saw free space there.
  int blobs = 0;
  // - maps as a local SLAM makes them: each scan inserted at its pose off by this SD (the scan
  //   matcher's error, per scan), so that walls are a few cells thick and not quite straight;
  //   with laser.range_sigma_m the laser's own noise.
  double pose_sigma_m = 0.0;
  double pose_sigma_rad = 0.0;
};

// Named levels of inconsistency for the tests and the benchmark (docs/grid.md):
//   0 clean; 1 mild: 10 % of A's walls missing + 4 blobs in B; 2: 20 % + 8 blobs;
//   3 strongest: a third of A's walls missing + 12 blobs. Levels 1-3 overlap in part (as two
//   vehicles' maps do) and are maps as a local SLAM makes them: 5 cm of range noise, each scan
//   inserted 10 cm and 0.75° (SD) off its pose.
inline constexpr int kInconsistencyLevels = 4;
MergeCaseOptions inconsistency_level(int level);

struct MergeCase {
  World2D world;
  OccupancyGrid a;
  OccupancyGrid b;
  Pose2 a_start;  // the map frames, in the world
  Pose2 b_start;
  Pose2 truth_b_in_a;                // p_A = R(θ) p_B + t
  std::vector<Segment> blobs_world;  // the blobs' outlines (world frame)
  int walls_dropped_cells = 0;       // wall cells (p > 0.6) made unknown
  int walls_cells_before = 0;        // wall cells of that map before
};

MergeCase make_merge_case(std::uint64_t seed, const MergeCaseOptions& options = {});

}  // namespace vergence::grid
