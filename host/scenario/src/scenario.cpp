#include "vergence/scenario/scenario.hpp"

#include "vergence/active/landmark_file.hpp"
#include "vergence/common/nearest_names.hpp"
#include "vergence/common/read_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

namespace vergence::scenario {
namespace {

using common::nearest_names;

class Reader {
 public:
  Reader(const YAML::Node& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError{source_ + ": " + key + ": " + what};
  }
  std::string text(const char* key, bool required) const {
    const YAML::Node n = root_[key];
    if (!n) {
      if (required) fail(key, "missing");
      return {};
    }
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.as<std::string>();
  }
  double number(const char* key, double fallback, double min, double max) const {
    const YAML::Node n = root_[key];
    if (!n) return fallback;
    return number_of(n, key, min, max);
  }
  double number_of(const YAML::Node& n, const std::string& key, double min, double max) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(key, "must be a number");
    if (!std::isfinite(v) || v < min || v > max) {
      std::ostringstream s;
      s << "must be a number in [" << min << ", " << max << "]";
      fail(key, s.str());
    }
    return v;
  }
  std::vector<std::string> labels(const char* key, std::map<std::string, int>& lines) const {
    std::vector<std::string> out;
    const YAML::Node n = root_[key];
    if (!n) return out;
    if (!n.IsSequence()) fail(key, "must be a list of landmark labels");
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(key, "must be a list of landmark labels");
      lines[std::string(key) + "[" + std::to_string(out.size()) + "]"] = line_of(e);
      out.push_back(e.as<std::string>());
    }
    return out;
  }
  static int line_of(const YAML::Node& n) {
    const YAML::Mark mark = n.Mark();
    return mark.is_null() ? 0 : mark.line + 1;
  }
  std::filesystem::path path(const char* key, const std::filesystem::path& dir) const {
    const std::filesystem::path p = text(key, true);
    return p.is_absolute() ? p : (dir / p).lexically_normal();
  }
  const YAML::Node& root() const { return root_; }

 private:
  YAML::Node root_;
  std::string source_;
};

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& file) {
  const std::string source = file.string();
  if (yaml_text.size() > (1U << 20))
    throw ScenarioError{source + ": larger than 1 MiB; a scenario file is a few lines"};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError{source + ": not valid YAML: " + e.what()};
  }
  if (!root.IsMap()) throw ScenarioError{source + ": a scenario is a YAML map"};
  static const std::set<std::string> kKeys{"name",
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
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (!kKeys.contains(key)) throw ScenarioError{source + ": unknown key '" + key + "'"};
    }
    const Reader r{root, source};
    const std::filesystem::path dir = file.parent_path();
    Scenario s;
    s.file = file;
    s.name = r.text("name", true);
    s.description = r.text("description", false);
    s.world = r.path("world", dir);
    s.robot = r.path("robot", dir);
    s.head_geometry = r.path("head_geometry", dir);
    s.plan = r.path("plan", dir);
    for (const char* key : {"world", "robot", "head_geometry", "plan", "refixate"}) {
      if (const YAML::Node n = root[key]) s.lines[key] = Reader::line_of(n);
    }
    s.max_sim_time_s = r.number("max_sim_time_s", s.max_sim_time_s, 1.0, 86400.0);
    s.frame_rate_hz = r.number("frame_rate_hz", s.frame_rate_hz, 1.0, 100.0);
    const std::string fixation = r.text("fixation", false);
    if (fixation.empty() || fixation == "switching") {
      s.fixation = FixationPolicy::switching;
    } else if (fixation == "track") {
      s.fixation = FixationPolicy::track;
    } else if (fixation == "scripted") {
      s.fixation = FixationPolicy::scripted;
    } else {
      r.fail("fixation", "must be 'switching', 'track' or 'scripted', not '" + fixation + "'");
    }
    if (const YAML::Node legs = root["script"]) {
      if (!legs.IsSequence()) r.fail("script", "must be a list (one per plan leg) of label lists");
      for (const auto& leg : legs) {
        if (!leg.IsSequence()) r.fail("script", "must be a list (one per plan leg) of label lists");
        std::vector<std::string> labels;
        for (const auto& l : leg) {
          if (!l.IsScalar()) r.fail("script", "labels must be strings");
          s.lines["script[" + std::to_string(s.script.size()) + "][" +
                  std::to_string(labels.size()) + "]"] = Reader::line_of(l);
          labels.push_back(l.as<std::string>());
        }
        s.script.push_back(std::move(labels));
      }
    }
    s.refixate = r.text("refixate", false);
    if (s.fixation == FixationPolicy::scripted && s.script.empty())
      r.fail("script", "fixation: scripted needs a script");
    s.min_visible_features =
        static_cast<int>(r.number("min_visible_features", s.min_visible_features, 1, 20));
    s.delete_min_attempts =
        static_cast<int>(r.number("delete_min_attempts", s.delete_min_attempts, 1, 1000));
    s.initial_features = static_cast<int>(r.number("initial_features", 0, 0, 20));
    if (const YAML::Node f = root["final_selection"]) {
      bool v = false;
      if (!f.IsScalar() || !YAML::convert<bool>::decode(f, v))
        r.fail("final_selection", "must be true or false");
      s.final_selection = v;
    }
    s.stationary_measurements =
        static_cast<int>(r.number("stationary_measurements", s.stationary_measurements, 0, 100));
    if (const YAML::Node h = root["head_limits"]) {
      if (!h.IsMap()) r.fail("head_limits", "must be a map");
      if (!h["max_velocity_rad_s"] || !h["max_accel_rad_s2"])
        r.fail("head_limits", "needs max_velocity_rad_s and max_accel_rad_s2");
      s.set_head_limits = true;
      s.head_max_velocity_rad_s =
          r.number_of(h["max_velocity_rad_s"], "head_limits.max_velocity_rad_s", 0.05, 50.0);
      s.head_max_accel_rad_s2 =
          r.number_of(h["max_accel_rad_s2"], "head_limits.max_accel_rad_s2", 0.1, 2000.0);
    }
    s.known_landmarks = r.labels("known_landmarks", s.lines);
    s.obstacles = r.labels("obstacles", s.lines);
    if (const YAML::Node p = root["prior_landmarks"]) {
      if (!p.IsSequence()) r.fail("prior_landmarks", "must be a list of {label, sigma_m}");
      for (const auto& e : p) {
        if (!e.IsMap() || !e["label"] || !e["label"].IsScalar())
          r.fail("prior_landmarks", "each entry needs a label");
        PriorLandmark pl;
        s.lines["prior_landmarks[" + std::to_string(s.prior_landmarks.size()) + "].label"] =
            Reader::line_of(e["label"]);
        pl.label = e["label"].as<std::string>();
        if (e["sigma_m"]) pl.sigma_m = r.number_of(e["sigma_m"], "prior_landmarks.sigma_m", 0, 10);
        s.prior_landmarks.push_back(pl);
      }
    }
    s.slip_scale = r.number("slip_scale", s.slip_scale, 0.0, 100.0);
    if (const YAML::Node o = root["odometry_noise"]) {
      if (!o.IsMap()) r.fail("odometry_noise", "must be a map");
      for (const auto& kv : o) {
        const std::string k = kv.first.as<std::string>();
        const std::string key = "odometry_noise." + k;
        if (k == "translation_fraction") {
          s.odometry_translation_fraction = r.number_of(kv.second, key.c_str(), 0.0, 1.0);
        } else if (k == "rotation_fraction") {
          s.odometry_rotation_fraction = r.number_of(kv.second, key.c_str(), 0.0, 1.0);
        } else if (k == "rotation_per_m_rad") {
          s.odometry_rotation_per_m_rad = r.number_of(kv.second, key.c_str(), 0.0, 1.0);
        } else {
          r.fail("odometry_noise", "unknown key '" + k +
                                       "' (expected translation_fraction, rotation_fraction, "
                                       "rotation_per_m_rad)");
        }
      }
    }
    if (const YAML::Node t = root["snapshot_times_s"]) {
      if (!t.IsSequence()) r.fail("snapshot_times_s", "must be a list of times");
      for (const auto& e : t)
        s.snapshot_times_s.push_back(r.number_of(e, "snapshot_times_s", 0, 86400));
    }
    return s;
  } catch (const YAML::Exception& e) {
    throw ScenarioError{source + ": " + e.what()};
  }
}

std::string read_scenario_file(const std::filesystem::path& file) {
  // A scenario file is a few lines; parse_scenario refuses more than 1 MiB as well.
  const common::FileText text = common::read_file_bounded(file, 1U << 20U);
  if (!text.ok) throw ScenarioError{file.string() + ": the scenario file " + text.error};
  return text.text;
}

Scenario load_scenario(const std::filesystem::path& file) {
  return parse_scenario(read_scenario_file(file), file);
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
                                      bool head_geometry_overridden) {
  CheckedScenario out;
  out.scenario = load_scenario(file);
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
  if (text.size() > (1U << 20))
    throw ScenarioError{file.string() + ": larger than 1 MiB; a scenario file is a few lines"};
  try {
    const YAML::Node root = YAML::Load(text);
    if (root.IsMap() && root["kind"] && root["kind"].IsScalar())
      return root["kind"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw ScenarioError{file.string() + ": not valid YAML: " + e.what()};
  }
  return "active-slam";
}

std::filesystem::path resolve_scenario(const std::string& name_or_path,
                                       const std::filesystem::path& config_dir) {
  const std::filesystem::path p{name_or_path};
  if (p.has_extension() || name_or_path.find('/') != std::string::npos) return p;
  return config_dir / "scenarios" / (name_or_path + ".yaml");
}

}  // namespace vergence::scenario
