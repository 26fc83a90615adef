// Navigation plans: waypoints in the world frame W and obstacle rules attached to labelled
// landmarks (Davison & Murray 2002, §VI and §VIII), read from YAML files in config/plans/.
//
// Frames. W has x to the left, y up and z forward (the robot starts at the origin facing +z).
// A robot pose on the ground is (x_m, z_m, phi_rad); phi is measured from +z towards +x, i.e.
// counter-clockwise seen from above, so positive phi is a turn to the left. The robot's forward
// direction in (x, z) is (sin phi, cos phi), its left is (cos phi, -sin phi).
//
// Plan file schema (docs/nav.md has the full description):
//
//   name: corridor-round-trip  # optional, default: the file's stem
//   mode: continuous           # continuous (default) | steps
//   step_m: 1.0                # steps: stand still after every step_m travelled (> 0)
//   speed_mps: 0.3             # cruising speed (> 0), capped by the vehicle's limit
//   arrive_tolerance_m: 0.15   # a waypoint is reached within this distance (> 0)
//   laps: 2                    # the waypoint list is driven this many times (integer >= 1)
//   waypoints: [[0.0, 6.0], [0.0, 0.0]]   # required, non-empty; [x_m, z_m] in W
//   rules:                     # optional
//     - {keep: left, of: bench_1, clearance_m: 0.6}  # keep: left | right; clearance_m >= 0
//
// Every key is optional except `waypoints`; unknown keys are errors. Every number must be finite.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace vergence::nav {

// A point on the ground in W.
struct Waypoint {
  double x_m = 0.0;
  double z_m = 0.0;
};

// Which side of a landmark the robot keeps to. "Keep left of A" (kLeft): the robot passes A on
// the left of A as seen along the direction of travel, i.e. with A on the robot's right.
enum class Side { left, right };

struct ObstacleRule {
  std::string landmark;      // label of a landmark in the map
  Side side = Side::left;    // the side of the landmark that the robot keeps to
  double clearance_m = 0.6;  // distance from the landmark of the point steered at to pass it
  int line = 0;              // 1-based line of `of` in the plan file (0: built in code)
};

enum class MotionMode {
  continuous,  // drive without stopping (§VI)
  steps,       // stop after every step_m, so the head can change fixation (§VI, §VIII)
};

struct Plan {
  std::string name;
  std::vector<Waypoint> waypoints;  // at least one
  double arrive_tolerance_m = 0.15;
  double speed_mps = 0.3;  // > 0
  MotionMode mode = MotionMode::continuous;
  double step_m = 1.0;  // kSteps: stop after every step_m travelled
  int laps = 1;         // the waypoint list is driven this many times (round trips)
  std::vector<ObstacleRule> rules;
};

// A plan that cannot be used. what() is "SOURCE[:LINE]: what is wrong (key path)", e.g.
// "plans/a.yaml:4: expected a finite number > 0, got '-1' (speed_mps)".
class NavError : public std::runtime_error {
 public:
  NavError(std::string source, int line, std::string key, const std::string& problem);

  const std::string& source() const { return source_; }
  int line() const { return line_; }  // 1-based, 0 when unknown
  const std::string& key() const { return key_; }

 private:
  std::string source_;
  int line_ = 0;
  std::string key_;
};

// Parses a plan file's text; `source` names it in errors. Throws NavError for anything that is
// not a valid plan (yaml-cpp's exceptions are wrapped).
Plan parse_plan(const std::string& yaml_text, const std::string& source);

// Reads and parses a plan file. Throws NavError (naming the file) when it cannot be read or is
// not a valid plan.
Plan load_plan(const std::filesystem::path& path);

// Checks a plan built in code (the parser already did): waypoints present and finite, speeds,
// tolerance and step positive, laps >= 1, rules with a label and a clearance >= 0. Throws NavError
// with `source` as its source.
void validate_plan(const Plan& plan, const std::string& source);

}  // namespace vergence::nav
