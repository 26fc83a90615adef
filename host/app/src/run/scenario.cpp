#include "vergence/app/run/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace vergence::app {
namespace {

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
  std::vector<std::string> labels(const char* key) const {
    std::vector<std::string> out;
    const YAML::Node n = root_[key];
    if (!n) return out;
    if (!n.IsSequence()) fail(key, "must be a list of landmark labels");
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(key, "must be a list of landmark labels");
      out.push_back(e.as<std::string>());
    }
    return out;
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
    s.max_sim_time_s = r.number("max_sim_time_s", s.max_sim_time_s, 1.0, 86400.0);
    s.frame_rate_hz = r.number("frame_rate_hz", s.frame_rate_hz, 1.0, 100.0);
    const std::string fixation = r.text("fixation", false);
    if (fixation.empty() || fixation == "switching") {
      s.fixation = FixationPolicy::kSwitching;
    } else if (fixation == "track") {
      s.fixation = FixationPolicy::kTrack;
    } else if (fixation == "scripted") {
      s.fixation = FixationPolicy::kScripted;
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
          labels.push_back(l.as<std::string>());
        }
        s.script.push_back(std::move(labels));
      }
    }
    s.refixate = r.text("refixate", false);
    if (s.fixation == FixationPolicy::kScripted && s.script.empty())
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
    s.known_landmarks = r.labels("known_landmarks");
    s.obstacles = r.labels("obstacles");
    if (const YAML::Node p = root["prior_landmarks"]) {
      if (!p.IsSequence()) r.fail("prior_landmarks", "must be a list of {label, sigma_m}");
      for (const auto& e : p) {
        if (!e.IsMap() || !e["label"] || !e["label"].IsScalar())
          r.fail("prior_landmarks", "each entry needs a label");
        PriorLandmark pl;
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
  std::ifstream in{file};
  if (!in) throw ScenarioError{file.string() + ": cannot open the scenario file"};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Scenario load_scenario(const std::filesystem::path& file) {
  return parse_scenario(read_scenario_file(file), file);
}

std::filesystem::path resolve_scenario(const std::string& name_or_path,
                                       const std::filesystem::path& config_dir) {
  const std::filesystem::path p{name_or_path};
  if (p.has_extension() || name_or_path.find('/') != std::string::npos) return p;
  return config_dir / "scenarios" / (name_or_path + ".yaml");
}

}  // namespace vergence::app
