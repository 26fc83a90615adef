// What one `vergence run` records, step by step, for its outputs (metrics.json, the TUM
// trajectories, map.yaml and report.html). The pipeline fills a RunRecord; report.hpp turns it
// into files. Frames and units as everywhere: world frame W with x left, y up, z forward; the
// robot pose on the ground plane is (x, z, phi), phi from +z towards +x.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vergence/common/pose.hpp"

namespace vergence::report {

// The truth of a run on a real robot: unknown, written as NaN (null in metrics.json; left out
// of trajectory_gt.tum and the figures).
inline constexpr common::GroundPose kUnknownPose{std::numeric_limits<double>::quiet_NaN(),
                                                 std::numeric_limits<double>::quiet_NaN(),
                                                 std::numeric_limits<double>::quiet_NaN()};

// One feature of the map at a moment: the estimate with its world-frame covariance, and the
// truth when the simulation knows it (the nearest scene point the feature was initialised on).
struct FeatureSnapshot {
  std::uint32_t id = 0;
  std::string label;               // a landmark's label from the world file; empty otherwise
  std::string kind = "estimated";  // "estimated", "prior" or "known"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  std::optional<Eigen::Vector3d> truth;
  std::uint32_t attempts = 0;
  std::uint32_t successes = 0;
};

// One filter step (one camera frame interval).
struct StepRecord {
  double t_s = 0.0;
  common::GroundPose truth = kUnknownPose;
  common::GroundPose estimate;
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();  // over (x, z, phi)
  // The feature fixated (searched for) in this step, if any, and whether it was measured.
  std::optional<std::uint32_t> fixated;
  bool measured = false;
  // V_S of every feature visible at this step, by id.
  std::vector<std::pair<std::uint32_t, double>> volumes;
};

// The map and the robot at a chosen moment (the top-view figures of the report).
struct Snapshot {
  double t_s = 0.0;
  std::string caption;
  common::GroundPose truth = kUnknownPose;
  common::GroundPose estimate;
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();
  std::vector<FeatureSnapshot> features;
};

// A line on the ground plane for the report's top view (walls, bench outlines), in W.
struct Segment2 {
  double x0_m = 0.0, z0_m = 0.0, x1_m = 0.0, z1_m = 0.0;
};

// What a replay (`vergence replay`) was asked: metrics.json "replay".
struct ReplayInfo {
  std::string recording;              // the file replayed
  std::optional<double> from_s;       // --from: the outputs hold the run from here on
  std::optional<double> to_s;         // --to: the run ended here
  bool realtime = false;              // --realtime
  std::vector<std::string> settings;  // the --set key=value given
  bool exact = true;  // every robot call answered as recorded (up to --to, when given)
};

struct RunRecord {
  std::string scenario;
  std::uint64_t seed = 0;
  std::vector<StepRecord> steps;
  std::vector<Snapshot> snapshots;
  std::vector<FeatureSnapshot> final_map;
  std::vector<std::pair<double, double>> waypoints;  // (x_m, z_m) in W, in plan order
  std::vector<Segment2> scene_outline;
  // Counters of the active behaviour.
  std::uint64_t features_initialised = 0;
  std::uint64_t features_deleted = 0;
  std::uint64_t measurements = 0;         // accepted updates
  std::uint64_t failed_measurements = 0;  // searches that found nothing or were gated out
  std::uint64_t fixation_switches = 0;    // saccades from one feature to another
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  // How the run ended early, if it did (metrics.json "interrupted", "head_link_lost"):
  // stopped by a signal ("SIGINT", "SIGTERM"; empty: not interrupted), or the head controller
  // lost at this robot time (the message says where and for how long).
  std::string interrupted_by;
  std::optional<double> head_link_lost_at_s;
  std::string head_link_lost_message;
  // The head controller latched a fault on a head axis at this robot time (metrics.json
  // "head_faulted"); the message names the axes and faults.
  std::optional<double> head_faulted_at_s;
  std::string head_faulted_message;
  // Scenario-specific numbers (e.g. "obstacle_bench_1_side": +1 left, -1 right) that the system
  // tests assert on; written into metrics.json next to the standard ones.
  std::vector<std::pair<std::string, double>> extra_metrics;
  // Set for a replay.
  std::optional<ReplayInfo> replay;
};

}  // namespace vergence::report
