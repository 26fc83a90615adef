// Plan files (docs/nav.md): parsing, validation and the errors that name what is wrong.
#include "vergence/nav/plan.hpp"

#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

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

using common::yaml::Range;
using common::yaml::Reader;

void throw_nav_error(const common::yaml::Problem& p) {
  throw NavError(p.source, p.line, p.key, p.what);
}

Waypoint read_waypoint(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 2) {
    r.fail(node, key, "expected a point [x_m, z_m], got " + Reader::shown(node));
  }
  return {r.number(node[0], key + "[0]", Range::any()),
          r.number(node[1], key + "[1]", Range::any())};
}

ObstacleRule read_rule(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap())
    r.fail(node, key, "expected a map {keep, of, clearance_m}, got " + Reader::shown(node));
  r.expect_keys(node, key, {"keep", "of", "clearance_m"});
  ObstacleRule rule;
  const YAML::Node keep = node["keep"];
  if (!keep.IsDefined()) r.fail(node, key + ".keep", "missing; expected left or right");
  rule.side = r.choice<Side>(keep, key + ".keep", {{"left", Side::left}, {"right", Side::right}});
  const YAML::Node of = node["of"];
  if (!of.IsDefined()) r.fail(node, key + ".of", "missing; expected a landmark label");
  rule.landmark = r.text(of, key + ".of");
  if (const YAML::Mark mark = of.Mark(); !mark.is_null()) rule.line = mark.line + 1;
  if (const YAML::Node c = node["clearance_m"]; c.IsDefined()) {
    rule.clearance_m = r.number(c, key + ".clearance_m", Range::at_least(0.0));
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
    plan.mode = r.choice<MotionMode>(
        n, "mode", {{"continuous", MotionMode::continuous}, {"steps", MotionMode::steps}});
  }
  if (const YAML::Node n = root["step_m"]; n.IsDefined()) {
    plan.step_m = r.number(n, "step_m", Range::above(0.0));
  }
  if (const YAML::Node n = root["speed_mps"]; n.IsDefined()) {
    plan.speed_mps = r.number(n, "speed_mps", Range::above(0.0));
  }
  if (const YAML::Node n = root["arrive_tolerance_m"]; n.IsDefined()) {
    plan.arrive_tolerance_m = r.number(n, "arrive_tolerance_m", Range::above(0.0));
  }
  if (const YAML::Node n = root["laps"]; n.IsDefined()) {
    plan.laps = static_cast<int>(r.integer(n, "laps", 1, kMaxLaps));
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
  const Reader reader{source, throw_nav_error};
  const YAML::Node root =
      reader.load(yaml_text, kMaxBytes, kMaxDepth, "a plan (a map with at least waypoints)");
  Plan plan;
  try {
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
