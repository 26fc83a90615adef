// A scenario of `vergence run` (config/scenarios/NAME.yaml): which world, robot, head and plan,
// and how the active behaviour is set up. Paths inside are relative to the scenario file.
//
//   name: corridor-round-trip
//   description: free text
//   world: ../worlds/corridor.yaml
//   robot: ../robot/default.yaml               # the plant (simulation only)
//   head_geometry: ../robot/head-geometry.yaml  # the head's truth and the host's model
//   plan: ../plans/corridor-round-trip.yaml     # host/nav plan
//   max_sim_time_s: 300                         # the run stops here in any case
//   frame_rate_hz: 10                           # camera frames (measurement interval 1/rate)
//   fixation: switching                         # switching (§V-B) | track | scripted
//   min_visible_features: 2                     # map upkeep (§V-C): acquire below this
//   delete_min_attempts: 10                     # ... delete after > 50 % failures of >= this many
//   head_limits: {max_velocity_rad_s: 8, max_accel_rad_s2: 150}   # optional: written to the node
//   known_landmarks: [target_a]                 # labels in the world file: zero covariance
//   prior_landmarks: [{label: target_b, sigma_m: 0.1}]  # partly known: mean drawn around truth
//   obstacles: [bench_1]                        # labelled landmarks the plan's rules refer to
//   stationary_measurements: 4                  # measurements at each stop of a step plan
//   snapshot_times_s: [20, 40]                  # top views in the report (start/end always)
//   slip_scale: 4                               # the robot file's wheel slip noise times this
//   odometry_noise: {translation_fraction: 0.05, rotation_fraction: 0.05,
//                    rotation_per_m_rad: 0.02}  # the host's odometry model (slam::OdometryOptions)
#pragma once

#include "vergence/active/active_mapper.hpp"
#include "vergence/nav/plan.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}  // namespace YAML
namespace vergence::common::yaml {
class Reader;
}  // namespace vergence::common::yaml

namespace vergence::scenario {

// The one error of the scenario library: a scenario file that cannot be read or is wrong
// ("FILE:LINE: what was expected, got what (key.path)"), a reference in it that names nothing
// ("FILE:LINE: KEY: 'bad' names no landmark ... (nearest: a, b)"), and a run asked for a
// landmark its world does not have.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How the head chooses what to fixate: the active mapper's own policy (switching, track,
// scripted), named in the scenario file.
using active::FixationPolicy;

struct PriorLandmark {
  std::string label;
  double sigma_m = 0.1;
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  std::filesystem::path world;
  std::filesystem::path robot;
  std::filesystem::path head_geometry;
  std::filesystem::path plan;
  double max_sim_time_s = 300.0;
  double frame_rate_hz = 10.0;
  FixationPolicy fixation = FixationPolicy::switching;
  int min_visible_features = 2;
  int delete_min_attempts = 10;
  bool set_head_limits = false;
  double head_max_velocity_rad_s = 0.0;
  double head_max_accel_rad_s2 = 0.0;
  std::vector<std::string> known_landmarks;
  std::vector<PriorLandmark> prior_landmarks;
  std::vector<std::string> obstacles;
  int stationary_measurements = 4;
  std::vector<double> snapshot_times_s;
  std::vector<std::vector<std::string>> script;  // kScripted: labels per plan leg
  std::string refixate;                          // kScripted: label measured again at the end
  int initial_features = 0;                      // acquired, standing, before setting off
  bool final_selection = false;                  // §V-A at the end (see pipeline.hpp)
  double slip_scale = 1.0;                       // scales the plant's slip noise (simulation)
  // The host's odometry noise model; unset keys keep slam::OdometryOptions' defaults.
  std::optional<double> odometry_translation_fraction;
  std::optional<double> odometry_rotation_fraction;
  std::optional<double> odometry_rotation_per_m_rad;
  // Where each cross-reference stands in the file, for the errors of check_references: the
  // 1-based line by key path ("world", "plan", "obstacles[1]", "prior_landmarks[0].label",
  // "script[0][2]", "refixate", ...).
  std::map<std::string, int> lines;
  int line_of(const std::string& key) const {
    const auto it = lines.find(key);
    return it == lines.end() ? 0 : it->second;
  }
};

// A scenario with what it names: the plan, and the landmarks of its world file.
struct CheckedScenario {
  Scenario scenario;
  nav::Plan plan;
  std::vector<active::Landmark> landmarks;
};

// One `--set key=value` of `vergence run` and `vergence replay`: a key of the scenario file,
// dotted for a nested one (head_limits.max_velocity_rad_s), and its value as YAML text (3,
// true, track, [25, 50]), put in place of the file's before the file is read.
struct Setting {
  std::string key;
  std::string value;
  std::string text() const { return key + "=" + value; }
};
// "key=value" → Setting. ScenarioError "--set TEXT: ..." without '=', with an empty key or a
// line break.
Setting parse_setting(const std::string& key_equals_value);
// The keys --set takes: every key of a scenario file, with head_limits.* and odometry_noise.*.
std::vector<std::string> setting_keys();
// The reading of a scenario file of any kind with `settings` put in first. Loads `yaml_text`
// (at most 1 MiB, nesting 8) expecting `expected` ("a scenario (a map)"), puts each setting in
// place of the file's (its key one of `keys`, dotted for a key of a nested map, made if
// missing), then calls `read`, whose Reader reports a problem by throwing. Every problem ends as
// a ScenarioError said as the user caused it: "--set KEY=VALUE: expected ..., got ..." when a
// setting did, "FILE:LINE: ... (key)" when the file did. parse_scenario is this with
// setting_keys(); the cooperative-grid scenarios' parser (sim/campus.hpp) with theirs.
void read_scenario_text(
    const std::string& yaml_text, const std::filesystem::path& file,
    const std::vector<Setting>& settings, const std::vector<std::string>& keys,
    const std::string& expected,
    const std::function<void(const common::yaml::Reader&, const YAML::Node&)>& read);

// Settings as a recording's metadata keeps them ("set": one key=value a line), and back.
std::string settings_text(const std::vector<Setting>& settings);
std::vector<Setting> parse_settings_text(const std::string& text);

// Throws ScenarioError "FILE:LINE: what was expected, got what (key.path)" (the common YAML
// reader's form): unknown keys, values of the wrong type or out of range, missing files.
// `settings` replace (or add) their keys before the file is read, and are checked as the file
// is: an unknown key is "--set KEY=VALUE: unknown key KEY (nearest: ...)", a bad value
// "--set KEY=VALUE: expected ..., got ...", naming what the key takes.
Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& file,
                        const std::vector<Setting>& settings = {});
Scenario load_scenario(const std::filesystem::path& file,
                       const std::vector<Setting>& settings = {});
// load_scenario, then every cross-reference checked at load time, before anything starts: the
// files it names (world, robot, head_geometry, plan) exist, the plan and the world's landmarks
// (active::load_landmarks: the prior-knowledge part of the world file, read without hil; the
// simulator checks the rest of the world when it loads it) are valid, every landmark label
// (known_landmarks, prior_landmarks, obstacles, script, refixate, and the plan's rules[].of) names
// a landmark of the world, and every rule's landmark is one of the scenario's obstacles (otherwise
// the navigator never sees it and the rule is silently off). Throws ScenarioError "FILE:LINE: KEY:
// 'bad' ... (nearest: a, b)" naming the file that holds the bad reference; NavError and ActiveError
// of the plan and the landmarks pass through. `head_geometry_overridden` (vergence run
// --head-geometry): the scenario's own head file is not used, so it need not exist. `settings`
// as for parse_scenario.
CheckedScenario load_checked_scenario(const std::filesystem::path& file,
                                      bool head_geometry_overridden = false,
                                      const std::vector<Setting>& settings = {});
// The label checks of load_checked_scenario on parts already loaded.
void check_references(const Scenario& sc, const nav::Plan& plan,
                      const std::vector<active::Landmark>& landmarks);

// "cooperative-grid" for a campus scenario (host/sim, campus.hpp), "active-slam" (the default)
// for the others. Throws ScenarioError when the file cannot be read or is not YAML.
std::string scenario_kind(const std::filesystem::path& file);

// The text of a scenario file; ScenarioError when it cannot be read.
std::string read_scenario_file(const std::filesystem::path& file);
// NAME → config/scenarios/NAME.yaml under `config_dir`; a path to a file is taken as it is.
std::filesystem::path resolve_scenario(const std::string& name_or_path,
                                       const std::filesystem::path& config_dir);

}  // namespace vergence::scenario
