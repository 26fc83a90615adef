// Plan files (docs/nav.md): parsing, validation and the errors that name what is wrong.
#include "vergence/nav/plan.hpp"

#include "vergence/common/read_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>

namespace vergence::nav {

NavError::NavError(std::string source, int line, std::string key, const std::string& problem)
    : std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : std::string{}) + ": " +
                         problem + (key.empty() ? std::string{} : " (" + key + ")")),
      source_(std::move(source)),
      line_(line),
      key_(std::move(key)) {}

namespace {

constexpr int kMaxLaps = 100000;
constexpr std::size_t kMaxBytes = 1U << 20U;
constexpr int kMaxDepth = 16;

// Walks the document, remembering the source for the errors.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const {
    int line = 0;
    if (node.IsDefined()) {
      const YAML::Mark mark = node.Mark();
      if (!mark.is_null()) line = mark.line + 1;
    }
    throw NavError(source_, line, key, problem);
  }

  static std::string shown(const YAML::Node& node) {
    if (node.IsScalar()) {
      std::string text = node.Scalar();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return "'" + text + "'";
    }
    if (node.IsMap()) return "a map";
    if (node.IsSequence()) return "a list";
    return "nothing";
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void expect_keys(const YAML::Node& map, const std::string& path,
                   std::initializer_list<std::string_view> allowed) const {
    for (const auto& entry : map) {
      if (!entry.first.IsScalar()) {
        fail(entry.first, path, "expected plain keys, got " + shown(entry.first));
      }
      const std::string key = entry.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const std::string_view a : allowed) {
          if (!list.empty()) list += ", ";
          list += a;
        }
        fail(entry.first, join(path, key), "unknown key; expected one of: " + list);
      }
    }
  }

  // A finite number; `minimum` bounds it from below (strictly when `strict`).
  double number(const YAML::Node& node, const std::string& key, double minimum, bool strict) const {
    const std::string expected =
        std::isinf(minimum)
            ? std::string("a finite number")
            : "a finite number " + std::string(strict ? "> " : ">= ") + format(minimum);
    double value = 0.0;
    bool ok = node.IsScalar();
    if (ok) {
      try {
        value = node.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(value) || (strict ? value <= minimum : value < minimum)) {
      fail(node, key, "expected " + expected + ", got " + shown(node));
    }
    return value;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) {
      fail(node, key, "expected a non-empty string, got " + shown(node));
    }
    return node.Scalar();
  }

 private:
  static std::string format(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }

  std::string source_;
};

Waypoint read_waypoint(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 2) {
    r.fail(node, key, "expected a point [x_m, z_m], got " + Reader::shown(node));
  }
  const double lowest = -std::numeric_limits<double>::infinity();
  return {r.number(node[0], key + "[0]", lowest, false),
          r.number(node[1], key + "[1]", lowest, false)};
}

ObstacleRule read_rule(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap())
    r.fail(node, key, "expected a map {keep, of, clearance_m}, got " + Reader::shown(node));
  r.expect_keys(node, key, {"keep", "of", "clearance_m"});
  ObstacleRule rule;
  const YAML::Node keep = node["keep"];
  if (!keep.IsDefined()) r.fail(node, key + ".keep", "missing; expected left or right");
  const std::string side = r.text(keep, key + ".keep");
  if (side == "left") {
    rule.side = Side::left;
  } else if (side == "right") {
    rule.side = Side::right;
  } else {
    r.fail(keep, key + ".keep", "expected left or right, got " + Reader::shown(keep));
  }
  const YAML::Node of = node["of"];
  if (!of.IsDefined()) r.fail(node, key + ".of", "missing; expected a landmark label");
  rule.landmark = r.text(of, key + ".of");
  if (const YAML::Mark mark = of.Mark(); !mark.is_null()) rule.line = mark.line + 1;
  if (const YAML::Node c = node["clearance_m"]; c.IsDefined()) {
    rule.clearance_m = r.number(c, key + ".clearance_m", 0.0, false);
  }
  return rule;
}

Plan read_plan(const Reader& r, const YAML::Node& root) {
  if (!root.IsMap()) r.fail(root, "", "expected a plan (a map), got " + Reader::shown(root));
  r.expect_keys(
      root, "",
      {"name", "mode", "step_m", "speed_mps", "arrive_tolerance_m", "laps", "waypoints", "rules"});
  Plan plan;
  plan.name = std::filesystem::path(r.source()).stem().string();
  if (const YAML::Node n = root["name"]; n.IsDefined()) plan.name = r.text(n, "name");
  if (const YAML::Node n = root["mode"]; n.IsDefined()) {
    const std::string mode = r.text(n, "mode");
    if (mode == "continuous") {
      plan.mode = MotionMode::continuous;
    } else if (mode == "steps") {
      plan.mode = MotionMode::steps;
    } else {
      r.fail(n, "mode", "expected continuous or steps, got " + Reader::shown(n));
    }
  }
  if (const YAML::Node n = root["step_m"]; n.IsDefined()) {
    plan.step_m = r.number(n, "step_m", 0.0, true);
  }
  if (const YAML::Node n = root["speed_mps"]; n.IsDefined()) {
    plan.speed_mps = r.number(n, "speed_mps", 0.0, true);
  }
  if (const YAML::Node n = root["arrive_tolerance_m"]; n.IsDefined()) {
    plan.arrive_tolerance_m = r.number(n, "arrive_tolerance_m", 0.0, true);
  }
  if (const YAML::Node n = root["laps"]; n.IsDefined()) {
    long long laps = 0;
    bool ok = n.IsScalar();
    if (ok) {
      try {
        laps = n.as<long long>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || laps < 1 || laps > kMaxLaps) {
      r.fail(
          n, "laps",
          "expected an integer in [1, " + std::to_string(kMaxLaps) + "], got " + Reader::shown(n));
    }
    plan.laps = static_cast<int>(laps);
  }
  const YAML::Node waypoints = root["waypoints"];
  if (!waypoints.IsDefined()) {
    r.fail(root, "waypoints", "missing; expected a list of points [x_m, z_m]");
  }
  if (!waypoints.IsSequence() || waypoints.size() == 0) {
    r.fail(waypoints, "waypoints",
           "expected a non-empty list of points [x_m, z_m], got " + Reader::shown(waypoints));
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    plan.waypoints.push_back(
        read_waypoint(r, waypoints[i], "waypoints[" + std::to_string(i) + "]"));
  }
  if (const YAML::Node rules = root["rules"]; rules.IsDefined() && !rules.IsNull()) {
    if (!rules.IsSequence()) {
      r.fail(rules, "rules", "expected a list of rules, got " + Reader::shown(rules));
    }
    for (std::size_t i = 0; i < rules.size(); ++i) {
      plan.rules.push_back(read_rule(r, rules[i], "rules[" + std::to_string(i) + "]"));
    }
  }
  return plan;
}

// yaml-cpp parses nested collections recursively; a hostile file could exhaust the stack. No
// plan nests more than three levels, so refuse deep nesting (and huge files) up front.
void check_shape(const std::string& source, const std::string& text) {
  if (text.size() > kMaxBytes) {
    throw NavError(source, 0, "",
                   "expected a plan under 1 MiB, got " + std::to_string(text.size()) + " bytes");
  }
  int flow_depth = 0;
  int line = 1;
  int dashes = 0;
  bool line_start = true;
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      dashes = 0;
      line_start = true;
      continue;
    }
    if (c == '[' || c == '{') ++flow_depth;
    if (c == ']' || c == '}') flow_depth = std::max(0, flow_depth - 1);
    if (line_start && c == '-') ++dashes;
    if (line_start && c != '-' && c != ' ') line_start = false;
    if (flow_depth > kMaxDepth || dashes > kMaxDepth) {
      throw NavError(source, line, "",
                     "expected at most " + std::to_string(kMaxDepth) + " levels of nesting");
    }
  }
}

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

void validate_plan(const Plan& plan, const std::string& source) {
  if (plan.waypoints.empty()) {
    throw NavError(source, 0, "waypoints", "expected at least one waypoint");
  }
  for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
    if (!finite(plan.waypoints[i].x_m) || !finite(plan.waypoints[i].z_m)) {
      throw NavError(source, 0, "waypoints[" + std::to_string(i) + "]",
                     "expected finite coordinates");
    }
  }
  if (!finite(plan.speed_mps) || plan.speed_mps <= 0.0) {
    throw NavError(source, 0, "speed_mps", "expected a finite number > 0");
  }
  if (!finite(plan.arrive_tolerance_m) || plan.arrive_tolerance_m <= 0.0) {
    throw NavError(source, 0, "arrive_tolerance_m", "expected a finite number > 0");
  }
  if (!finite(plan.step_m) || plan.step_m <= 0.0) {
    throw NavError(source, 0, "step_m", "expected a finite number > 0");
  }
  if (plan.laps < 1) throw NavError(source, 0, "laps", "expected an integer >= 1");
  for (std::size_t i = 0; i < plan.rules.size(); ++i) {
    const std::string key = "rules[" + std::to_string(i) + "]";
    if (plan.rules[i].landmark.empty()) {
      throw NavError(source, 0, key + ".of", "expected a landmark label");
    }
    if (!finite(plan.rules[i].clearance_m) || plan.rules[i].clearance_m < 0.0) {
      throw NavError(source, 0, key + ".clearance_m", "expected a finite number >= 0");
    }
  }
}

Plan parse_plan(const std::string& yaml_text, const std::string& source) {
  const Reader reader{source};
  check_shape(source, yaml_text);
  Plan plan;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsDefined() || root.IsNull()) {
      throw NavError(source, 0, "", "the plan is empty; expected a map with at least waypoints");
    }
    plan = read_plan(reader, root);
  } catch (const YAML::Exception& e) {
    throw NavError(source, e.mark.is_null() ? 0 : e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  validate_plan(plan, source);
  return plan;
}

Plan load_plan(const std::filesystem::path& path) {
  const common::FileText file = common::read_file_bounded(path, kMaxBytes);
  if (!file.ok) {
    throw NavError(path.string(), 0, "",
                   "the plan file " + file.error + "; plans live in config/plans/");
  }
  return parse_plan(file.text, path.string());
}

}  // namespace vergence::nav
