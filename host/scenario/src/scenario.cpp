// Scenario files of `vergence run` (scenario.hpp): read with the common YAML reader (every
// problem as "FILE:LINE: what was expected, got what (key.path)"), then checked against the files
// and the landmarks they name.
#include "vergence/scenario/scenario.hpp"

#include "vergence/active/landmark_file.hpp"
#include "vergence/common/nearest_names.hpp"
#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <initializer_list>
#include <map>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace vergence::scenario {
namespace {

using common::nearest_names;
using common::yaml::Range;
using common::yaml::Reader;

// A scenario file is a few lines (read_scenario_file refuses more as well); lists of lists
// (script) are its deepest nesting.
constexpr std::size_t kMaxBytes = 1U << 20U;
constexpr int kMaxDepth = 8;

void throw_scenario_error(const common::yaml::Problem& p) {
  throw ScenarioError{p.message()};
}

// A problem of parse_scenario, kept whole until it is known whether a --set caused it.
struct ScenarioProblem {
  common::yaml::Problem problem;
};

void throw_problem(const common::yaml::Problem& p) {
  throw ScenarioProblem{p};
}

// The keys of a scenario file, and of its two maps of numbers (what --set takes, too).
constexpr std::array<std::string_view, 23> kScenarioKeys{"name",
                                                         "description",
                                                         "world",
                                                         "robot",
                                                         "head_geometry",
                                                         "plan",
                                                         "max_sim_time_s",
                                                         "frame_rate_hz",
                                                         "fixation",
                                                         "min_visible_features",
                                                         "delete_min_attempts",
                                                         "head_limits",
                                                         "known_landmarks",
                                                         "prior_landmarks",
                                                         "obstacles",
                                                         "stationary_measurements",
                                                         "snapshot_times_s",
                                                         "script",
                                                         "refixate",
                                                         "initial_features",
                                                         "final_selection",
                                                         "slip_scale",
                                                         "odometry_noise"};
constexpr std::array<std::string_view, 2> kHeadLimitsKeys{"max_velocity_rad_s", "max_accel_rad_s2"};
constexpr std::array<std::string_view, 3> kOdometryNoiseKeys{
    "translation_fraction", "rotation_fraction", "rotation_per_m_rad"};

// The scenario's own view of a YAML map: its keys read with the checks of common::yaml, and the
// line of every cross-reference kept for check_references.
class ScenarioReader {
 public:
  ScenarioReader(const Reader& r, const YAML::Node& root, Scenario& s)
      : r_(r), root_(root), s_(s) {}

  YAML::Node node(const char* key) const { return root_[key]; }

  std::string required_text(const char* key, const char* what) const {
    const YAML::Node n = root_[key];
    if (!n.IsDefined()) r_.fail(root_, key, std::string{"missing; expected "} + what);
    return r_.text(n, key);
  }
  // Free text (may be empty); "" when absent.
  std::string optional_text(const char* key) const {
    const YAML::Node n = root_[key];
    if (!n.IsDefined()) return {};
    if (!n.IsScalar()) r_.fail(n, key, "expected a string, got " + Reader::shown(n));
    return n.Scalar();
  }
  // A file the scenario names, relative to the scenario file.
  std::filesystem::path path(const char* key, const std::filesystem::path& dir) const {
    const std::filesystem::path p = required_text(key, "a path to a file");
    s_.lines[key] = Reader::line_of(root_[key]);
    return p.is_absolute() ? p : (dir / p).lexically_normal();
  }
  double number(const char* key, double fallback, const Range& range) const {
    const YAML::Node n = root_[key];
    return n.IsDefined() ? r_.number(n, key, range) : fallback;
  }
  int integer(const char* key, int fallback, int min, int max) const {
    const YAML::Node n = root_[key];
    return n.IsDefined() ? static_cast<int>(r_.integer(n, key, min, max)) : fallback;
  }
  // A landmark label at `key`, its line kept.
  std::string label(const YAML::Node& n, const std::string& key) const {
    std::string text = r_.text(n, key);
    s_.lines[key] = Reader::line_of(n);
    return text;
  }
  std::vector<std::string> labels(const char* key) const {
    std::vector<std::string> out;
    const YAML::Node n = root_[key];
    if (!n.IsDefined()) return out;
    if (!n.IsSequence())
      r_.fail(n, key, "expected a list of landmark labels, got " + Reader::shown(n));
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(label(n[i], Reader::index(key, i)));
    return out;
  }

 private:
  const Reader& r_;
  const YAML::Node& root_;
  Scenario& s_;
};

void read_script(const Reader& r, const ScenarioReader& in, Scenario& s) {
  const YAML::Node legs = in.node("script");
  if (!legs.IsDefined()) return;
  if (!legs.IsSequence())
    r.fail(legs, "script",
           "expected a list (one per plan leg) of label lists, got " + Reader::shown(legs));
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const YAML::Node leg = legs[i];
    const std::string key = Reader::index("script", i);
    if (!leg.IsSequence())
      r.fail(leg, key,
             "expected a list of landmark labels (one plan leg), got " + Reader::shown(leg));
    std::vector<std::string> labels;
    for (std::size_t j = 0; j < leg.size(); ++j)
      labels.push_back(in.label(leg[j], Reader::index(key, j)));
    s.script.push_back(std::move(labels));
  }
}

void read_head_limits(const Reader& r, const ScenarioReader& in, Scenario& s) {
  const YAML::Node h = in.node("head_limits");
  if (!h.IsDefined()) return;
  r.expect_map(h, "head_limits", "a map {max_velocity_rad_s, max_accel_rad_s2}");
  r.expect_keys_in(h, "head_limits", kHeadLimitsKeys);
  for (const char* key : {"max_velocity_rad_s", "max_accel_rad_s2"}) {
    if (!h[key].IsDefined())
      r.fail(h, Reader::join("head_limits", key),
             "missing; head_limits needs max_velocity_rad_s and max_accel_rad_s2");
  }
  s.set_head_limits = true;
  s.head_max_velocity_rad_s = r.number(h["max_velocity_rad_s"], "head_limits.max_velocity_rad_s",
                                       Range::between(0.05, 50.0));
  s.head_max_accel_rad_s2 =
      r.number(h["max_accel_rad_s2"], "head_limits.max_accel_rad_s2", Range::between(0.1, 2000.0));
}

void read_prior_landmarks(const Reader& r, const ScenarioReader& in, Scenario& s) {
  const YAML::Node p = in.node("prior_landmarks");
  if (!p.IsDefined()) return;
  if (!p.IsSequence())
    r.fail(p, "prior_landmarks", "expected a list of {label, sigma_m}, got " + Reader::shown(p));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const YAML::Node e = p[i];
    const std::string key = Reader::index("prior_landmarks", i);
    r.expect_map(e, key, "a map {label, sigma_m}");
    r.expect_keys(e, key, {"label", "sigma_m"});
    if (!e["label"].IsDefined()) r.fail(e, key + ".label", "missing; expected a landmark label");
    PriorLandmark pl;
    pl.label = in.label(e["label"], key + ".label");
    if (const YAML::Node sigma = e["sigma_m"]; sigma.IsDefined())
      pl.sigma_m = r.number(sigma, key + ".sigma_m", Range::between(0.0, 10.0));
    s.prior_landmarks.push_back(pl);
  }
}

void read_odometry_noise(const Reader& r, const ScenarioReader& in, Scenario& s) {
  const YAML::Node o = in.node("odometry_noise");
  if (!o.IsDefined()) return;
  r.expect_map(o, "odometry_noise",
               "a map {translation_fraction, rotation_fraction, rotation_per_m_rad}");
  r.expect_keys_in(o, "odometry_noise", kOdometryNoiseKeys);
  const auto fraction = [&](const char* key, std::optional<double>& out) {
    if (const YAML::Node n = o[key]; n.IsDefined())
      out = r.number(n, Reader::join("odometry_noise", key), Range::between(0.0, 1.0));
  };
  fraction("translation_fraction", s.odometry_translation_fraction);
  fraction("rotation_fraction", s.odometry_rotation_fraction);
  fraction("rotation_per_m_rad", s.odometry_rotation_per_m_rad);
}

void read_snapshot_times(const Reader& r, const ScenarioReader& in, Scenario& s) {
  const YAML::Node t = in.node("snapshot_times_s");
  if (!t.IsDefined()) return;
  if (!t.IsSequence())
    r.fail(t, "snapshot_times_s", "expected a list of times (s), got " + Reader::shown(t));
  for (std::size_t i = 0; i < t.size(); ++i)
    s.snapshot_times_s.push_back(
        r.number(t[i], Reader::index("snapshot_times_s", i), Range::between(0.0, 86400.0)));
}

Scenario read_scenario(const Reader& r, const YAML::Node& root, const std::filesystem::path& file) {
  if (!root.IsMap())
    r.fail(root, "",
           "expected a scenario (a map of name, world, robot, ...), got " + Reader::shown(root));
  r.expect_keys_in(root, "", kScenarioKeys);
  Scenario s;
  const ScenarioReader in{r, root, s};
  const std::filesystem::path dir = file.parent_path();
  s.file = file;
  s.name = in.required_text("name", "the scenario's name");
  s.description = in.optional_text("description");
  s.world = in.path("world", dir);
  s.robot = in.path("robot", dir);
  s.head_geometry = in.path("head_geometry", dir);
  s.plan = in.path("plan", dir);
  s.max_sim_time_s = in.number("max_sim_time_s", s.max_sim_time_s, Range::between(1.0, 86400.0));
  s.frame_rate_hz = in.number("frame_rate_hz", s.frame_rate_hz, Range::between(1.0, 100.0));
  if (const YAML::Node f = in.node("fixation"); f.IsDefined()) {
    s.fixation = r.choice<FixationPolicy>(f, "fixation",
                                          {{"switching", FixationPolicy::switching},
                                           {"track", FixationPolicy::track},
                                           {"scripted", FixationPolicy::scripted}});
  }
  read_script(r, in, s);
  if (const YAML::Node n = in.node("refixate"); n.IsDefined()) s.refixate = in.label(n, "refixate");
  if (s.fixation == FixationPolicy::scripted && s.script.empty())
    r.fail(in.node("fixation"), "script",
           "missing; fixation: scripted needs a script (a list, one per plan leg, of label "
           "lists)");
  s.min_visible_features = in.integer("min_visible_features", s.min_visible_features, 1, 20);
  s.delete_min_attempts = in.integer("delete_min_attempts", s.delete_min_attempts, 1, 1000);
  s.initial_features = in.integer("initial_features", 0, 0, 20);
  if (const YAML::Node f = in.node("final_selection"); f.IsDefined())
    s.final_selection = r.boolean(f, "final_selection");
  s.stationary_measurements =
      in.integer("stationary_measurements", s.stationary_measurements, 0, 100);
  read_head_limits(r, in, s);
  s.known_landmarks = in.labels("known_landmarks");
  s.obstacles = in.labels("obstacles");
  read_prior_landmarks(r, in, s);
  s.slip_scale = in.number("slip_scale", s.slip_scale, Range::between(0.0, 100.0));
  read_odometry_noise(r, in, s);
  read_snapshot_times(r, in, s);
  return s;
}

}  // namespace

namespace {

std::string first_part(const std::string& key) {
  return key.substr(0, key.find_first_of(".["));
}

// The problem as the user caused it: by a --set of that key (or of the map it is in), said with
// the setting; otherwise as in the file.
std::string said(const common::yaml::Problem& p, const std::vector<Setting>& settings) {
  for (auto s = settings.rbegin(); s != settings.rend(); ++s) {
    if (p.key.empty() || first_part(p.key) != first_part(s->key)) continue;
    return "--set " + s->text() + ": " + p.what + (p.key == s->key ? "" : " (" + p.key + ")");
  }
  return p.message();
}

// Puts each setting's value in place of the file's (a nested key into its map, made if missing).
void apply_settings(YAML::Node& root, const std::vector<Setting>& settings,
                    const std::filesystem::path& file, const std::vector<std::string>& known) {
  for (const Setting& s : settings) {
    const std::string where = "--set " + s.text() + ": ";
    if (std::find(known.begin(), known.end(), s.key) == known.end()) {
      // A nested key of a known map is named among that map's keys.
      std::vector<std::string> near;
      const std::string prefix = first_part(s.key) + ".";
      for (const std::string& k : known)
        if (k.starts_with(prefix)) near.push_back(k);
      throw ScenarioError{where + "unknown key " + s.key + " (" +
                          nearest_names(s.key, near.empty() ? known : near) + ")"};
    }
    if (s.value.empty()) throw ScenarioError{where + "no value; give one (" + s.key + "=VALUE)"};
    const Reader value_reader{"--set " + s.text(), throw_scenario_error};
    const YAML::Node value = value_reader.load(s.value, 4096, kMaxDepth, "a value");
    const std::size_t dot = s.key.find('.');
    if (dot == std::string::npos) {
      root[s.key] = value;
      continue;
    }
    const std::string map = s.key.substr(0, dot);
    if (!root[map].IsDefined() || root[map].IsNull()) root[map] = YAML::Node{YAML::NodeType::Map};
    YAML::Node parent = root[map];
    if (!parent.IsMap())
      throw ScenarioError{where + file.string() + " has " + map + ": " + Reader::shown(parent) +
                          ", not a map to set " + s.key.substr(dot + 1) + " in"};
    parent[s.key.substr(dot + 1)] = value;
  }
}

}  // namespace

Setting parse_setting(const std::string& key_equals_value) {
  const std::size_t eq = key_equals_value.find('=');
  const std::string where = "--set " + key_equals_value + ": ";
  if (eq == std::string::npos)
    throw ScenarioError{where + "expected KEY=VALUE (e.g. min_visible_features=3)"};
  if (eq == 0) throw ScenarioError{where + "no key before '='"};
  if (key_equals_value.find_first_of("\r\n") != std::string::npos)
    throw ScenarioError{where + "a line break; give the value on one line"};
  return {key_equals_value.substr(0, eq), key_equals_value.substr(eq + 1)};
}

std::string settings_text(const std::vector<Setting>& settings) {
  std::string out;
  for (const Setting& s : settings)
    out += (out.empty() ? "" : "\n") + s.text();
  return out;
}

std::vector<Setting> parse_settings_text(const std::string& text) {
  std::vector<Setting> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    if (end > at) out.push_back(parse_setting(text.substr(at, end - at)));
    at = end + 1;
  }
  return out;
}

std::vector<std::string> setting_keys() {
  std::vector<std::string> keys{kScenarioKeys.begin(), kScenarioKeys.end()};
  for (const std::string_view k : kHeadLimitsKeys)
    keys.push_back("head_limits." + std::string{k});
  for (const std::string_view k : kOdometryNoiseKeys)
    keys.push_back("odometry_noise." + std::string{k});
  return keys;
}

void read_scenario_text(
    const std::string& yaml_text, const std::filesystem::path& file,
    const std::vector<Setting>& settings, const std::vector<std::string>& keys,
    const std::string& expected,
    const std::function<void(const common::yaml::Reader&, const YAML::Node&)>& read) {
  const Reader reader{file.string(), throw_problem};
  try {
    YAML::Node root = reader.load(yaml_text, kMaxBytes, kMaxDepth, expected);
    if (root.IsMap()) apply_settings(root, settings, file, keys);
    try {
      read(reader, root);
    } catch (const YAML::Exception& e) {
      reader.fail_at(e.mark.is_null() ? 0 : e.mark.line + 1, "", "not valid YAML: " + e.msg);
    }
  } catch (const ScenarioProblem& e) {
    throw ScenarioError{said(e.problem, settings)};
  }
}

Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& file,
                        const std::vector<Setting>& settings) {
  Scenario out;
  read_scenario_text(yaml_text, file, settings, setting_keys(), "a scenario (a map)",
                     [&](const Reader& reader, const YAML::Node& root) {
                       out = read_scenario(reader, root, file);
                     });
  return out;
}

std::string read_scenario_file(const std::filesystem::path& file) {
  // A scenario file is a few lines; parse_scenario refuses more than 1 MiB as well.
  const common::FileText text = common::read_file_bounded(file, 1U << 20U);
  if (!text.ok) throw ScenarioError{file.string() + ": the scenario file " + text.error};
  return text.text;
}

Scenario load_scenario(const std::filesystem::path& file, const std::vector<Setting>& settings) {
  return parse_scenario(read_scenario_file(file), file, settings);
}

namespace {

std::string at(const std::filesystem::path& file, int line) {
  return file.string() + (line > 0 ? ":" + std::to_string(line) : std::string{});
}

// A file the scenario names: it must be a regular file (the loaders say what is wrong inside).
void check_named_file(const Scenario& sc, const char* key, const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return;
  const bool exists = std::filesystem::exists(path, ec);
  const std::filesystem::path dir = path.parent_path();
  std::vector<std::string> siblings;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".yaml") siblings.push_back(e.path().filename().string());
  }
  std::sort(siblings.begin(), siblings.end());
  const std::string hint =
      ec ? "its folder " + dir.string() + " does not exist either"
         : nearest_names(path.filename().string(), siblings) + " in " + dir.string();
  throw ScenarioError{at(sc.file, sc.line_of(key)) + ": " + key + ": '" + path.string() + "' " +
                      (exists ? "is not a regular file" : "does not exist") + " (" + hint +
                      "; paths are relative to the scenario file)"};
}

}  // namespace

void check_references(const Scenario& sc, const nav::Plan& plan,
                      const std::vector<active::Landmark>& landmarks) {
  std::vector<std::string> labels;
  for (const auto& l : landmarks)
    labels.push_back(l.label);
  const auto known = [&](const std::string& label) {
    return std::find(labels.begin(), labels.end(), label) != labels.end();
  };
  const auto check = [&](const std::string& key, const std::string& label) {
    if (known(label)) return;
    throw ScenarioError{at(sc.file, sc.line_of(key)) + ": " + key + ": '" + label +
                        "' names no landmark of the world " + sc.world.string() + " (" +
                        nearest_names(label, labels) + ")"};
  };
  for (std::size_t i = 0; i < sc.known_landmarks.size(); ++i)
    check("known_landmarks[" + std::to_string(i) + "]", sc.known_landmarks[i]);
  for (std::size_t i = 0; i < sc.prior_landmarks.size(); ++i)
    check("prior_landmarks[" + std::to_string(i) + "].label", sc.prior_landmarks[i].label);
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
    check("obstacles[" + std::to_string(i) + "]", sc.obstacles[i]);
  for (std::size_t i = 0; i < sc.script.size(); ++i) {
    for (std::size_t j = 0; j < sc.script[i].size(); ++j)
      check("script[" + std::to_string(i) + "][" + std::to_string(j) + "]", sc.script[i][j]);
  }
  if (!sc.refixate.empty()) check("refixate", sc.refixate);
  // The plan's rules: a label that names nothing, or a landmark the scenario does not hand the
  // navigator as an obstacle, would turn the rule off without a word.
  for (std::size_t i = 0; i < plan.rules.size(); ++i) {
    const nav::ObstacleRule& rule = plan.rules[i];
    const std::string where =
        at(sc.plan, rule.line) + ": rules[" + std::to_string(i) + "].of: '" + rule.landmark + "' ";
    if (!known(rule.landmark)) {
      throw ScenarioError{where + "names no landmark of the world " + sc.world.string() + " (" +
                          nearest_names(rule.landmark, labels) + ")"};
    }
    if (std::find(sc.obstacles.begin(), sc.obstacles.end(), rule.landmark) == sc.obstacles.end()) {
      throw ScenarioError{where + "is not one of the obstacles of " + at(sc.file, 0) +
                          ", so the rule would never act: add it to that file's obstacles: [" +
                          rule.landmark + "]"};
    }
  }
}

CheckedScenario load_checked_scenario(const std::filesystem::path& file,
                                      bool head_geometry_overridden,
                                      const std::vector<Setting>& settings) {
  CheckedScenario out;
  out.scenario = load_scenario(file, settings);
  const Scenario& sc = out.scenario;
  check_named_file(sc, "world", sc.world);
  check_named_file(sc, "robot", sc.robot);
  if (!head_geometry_overridden) check_named_file(sc, "head_geometry", sc.head_geometry);
  check_named_file(sc, "plan", sc.plan);
  out.plan = nav::load_plan(sc.plan);
  out.landmarks = active::load_landmarks(sc.world);
  check_references(sc, out.plan, out.landmarks);
  return out;
}

std::string scenario_kind(const std::filesystem::path& file) {
  const std::string text = read_scenario_file(file);
  const Reader reader{file.string(), throw_scenario_error};
  const YAML::Node root = reader.load(text, kMaxBytes, kMaxDepth, "a scenario (a map)");
  if (root.IsMap() && root["kind"] && root["kind"].IsScalar()) return root["kind"].Scalar();
  return "active-slam";
}

std::filesystem::path resolve_scenario(const std::string& name_or_path,
                                       const std::filesystem::path& config_dir) {
  const std::filesystem::path p{name_or_path};
  if (p.has_extension() || name_or_path.find('/') != std::string::npos) return p;
  return config_dir / "scenarios" / (name_or_path + ".yaml");
}

}  // namespace vergence::scenario
