#include "vergence/plant/config.hpp"

#include "vergence/plant/axis.hpp"
#include "vergence/plant/read_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

namespace vergence::plant {

ConfigError::ConfigError(std::string file, int line, std::string key, std::string expected)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string{}) + ": " +
                         (key.empty() ? std::string{} : key + ": ") + expected),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      expected_(std::move(expected)) {}

namespace {

// Walks the document, remembering the file name for the errors.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& expected) const {
    int line = 0;
    if (node.IsDefined()) line = node.Mark().line + 1;
    throw ConfigError(file_, line, key, expected);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  static std::string shown(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsMap()) return "a map";
    if (node.IsSequence()) return "a list";
    return "nothing";
  }

  // `node` must be a map whose keys are all in `allowed`.
  void expect_map(const YAML::Node& node, const std::string& path,
                  std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(node, path, "expected a map, got " + shown(node));
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) fail(entry.first, path, "expected scalar keys");
      const std::string key = entry.first.Scalar();
      bool known = false;
      for (const char* a : allowed)
        known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed)
          list += (list.empty() ? "" : ", ") + std::string(a);
        fail(entry.first, join(path, key), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  YAML::Node child(const YAML::Node& map, const char* key) const { return map[key]; }

  // A number; `check` returns true when the value is acceptable, `expected` says what that is.
  double number(const YAML::Node& map, const std::string& path, const char* key,
                std::optional<double> fallback, const std::function<bool(double)>& check,
                const std::string& expected) const {
    const YAML::Node node = map[key];
    const std::string full = join(path, key);
    if (!node.IsDefined() || node.IsNull()) {
      if (fallback) return *fallback;
      fail(map, full, "missing; expected " + expected);
    }
    double value = 0.0;
    bool ok = node.IsScalar();
    if (ok) {
      try {
        value = node.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(value) || !check(value)) {
      fail(node, full, "expected " + expected + ", got " + shown(node));
    }
    return value;
  }

  std::int64_t integer(const YAML::Node& map, const std::string& path, const char* key,
                       std::optional<std::int64_t> fallback, std::int64_t min_value,
                       std::int64_t max_value) const {
    const YAML::Node node = map[key];
    const std::string full = join(path, key);
    const std::string expected =
        "an integer in [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]";
    if (!node.IsDefined() || node.IsNull()) {
      if (fallback) return *fallback;
      fail(map, full, "missing; expected " + expected);
    }
    std::int64_t value = 0;
    bool ok = node.IsScalar();
    if (ok) {
      try {
        value = node.as<std::int64_t>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || value < min_value || value > max_value) {
      fail(node, full, "expected " + expected + ", got " + shown(node));
    }
    return value;
  }

  std::string text(const YAML::Node& map, const std::string& path, const char* key,
                   std::optional<std::string> fallback) const {
    const YAML::Node node = map[key];
    const std::string full = join(path, key);
    if (!node.IsDefined() || node.IsNull()) {
      if (fallback) return *fallback;
      fail(map, full, "missing; expected a string");
    }
    if (!node.IsScalar() || node.Scalar().empty()) {
      fail(node, full, "expected a non-empty string, got " + shown(node));
    }
    return node.Scalar();
  }

  // One of a fixed set of words.
  std::size_t choice(const YAML::Node& map, const std::string& path, const char* key,
                     std::initializer_list<const char*> words, std::size_t fallback) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined() || node.IsNull()) return fallback;
    std::string list;
    for (const char* w : words)
      list += (list.empty() ? "" : " or ") + std::string("'") + w + "'";
    if (node.IsScalar()) {
      std::size_t i = 0;
      for (const char* w : words) {
        if (node.Scalar() == w) return i;
        ++i;
      }
    }
    fail(node, join(path, key), "expected " + list + ", got " + shown(node));
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

bool positive(double v) {
  return v > 0.0;
}
bool non_negative(double v) {
  return v >= 0.0;
}
bool any(double) {
  return true;
}

// Angles of joints and shafts: far beyond any mechanism, but small enough that counts of any
// encoder the loader accepts (up to 2^32 per revolution) stay inside 64 bits (found by
// fuzz_hil_robot_config: an index angle of -1e25 rad overflowed the encoder's count).
constexpr double kMaxAngleRad = 1000.0;
bool angle(double v) {
  return std::abs(v) <= kMaxAngleRad;
}
constexpr const char* kAngle = "a number of radians within +-1000";
// Positions on the ground: within 1000 km of the origin.
bool position(double v) {
  return std::abs(v) <= 1e6;
}

void read_motor(const Reader& r, const YAML::Node& node, const std::string& path,
                DcMotorParams& m) {
  r.expect_map(
      node, path,
      {"resistance_ohm", "inductance_h", "torque_constant_nm_per_a", "back_emf_v_s_per_rad",
       "rotor_inertia_kg_m2", "viscous_nm_s_per_rad", "coulomb_nm", "source"});
  m.resistance_ohm = r.number(node, path, "resistance_ohm", std::nullopt, positive, "a number > 0");
  m.inductance_h = r.number(node, path, "inductance_h", 0.0, non_negative, "a number >= 0");
  m.torque_constant_nm_per_a =
      r.number(node, path, "torque_constant_nm_per_a", std::nullopt, positive, "a number > 0");
  m.back_emf_v_s_per_rad =
      r.number(node, path, "back_emf_v_s_per_rad", std::nullopt, positive, "a number > 0");
  m.rotor_inertia_kg_m2 =
      r.number(node, path, "rotor_inertia_kg_m2", std::nullopt, positive, "a number > 0");
  m.viscous_nm_s_per_rad =
      r.number(node, path, "viscous_nm_s_per_rad", 0.0, non_negative, "a number >= 0");
  m.coulomb_nm = r.number(node, path, "coulomb_nm", 0.0, non_negative, "a number >= 0");
}

void read_axis(const Reader& r, const YAML::Node& node, const std::string& path, AxisParams& a) {
  r.expect_map(node, path,
               {"motor", "bridge", "gearbox", "load", "hard_stops", "current_sense", "encoder",
                "limit_switches", "initial_position_rad"});
  read_motor(r, node["motor"], Reader::join(path, "motor"), a.motor);

  if (const YAML::Node b = node["bridge"]; b.IsDefined()) {
    const std::string p = Reader::join(path, "bridge");
    r.expect_map(b, p, {"supply_v", "max_duty", "on_resistance_ohm"});
    a.bridge.supply_v = r.number(b, p, "supply_v", a.bridge.supply_v, positive, "a number > 0");
    a.bridge.max_duty = r.number(
        b, p, "max_duty", a.bridge.max_duty, [](double v) { return v > 0.0 && v <= 1.0; },
        "a number in (0, 1]");
    a.bridge.on_resistance_ohm =
        r.number(b, p, "on_resistance_ohm", 0.0, non_negative, "a number >= 0");
  }
  {
    const YAML::Node g = node["gearbox"];
    const std::string p = Reader::join(path, "gearbox");
    if (!g.IsDefined())
      r.fail(node, p, "missing; expected a map with ratio (and efficiency, backlash_rad)");
    r.expect_map(g, p, {"ratio", "efficiency", "backlash_rad", "source"});
    a.gearbox.ratio = r.number(g, p, "ratio", std::nullopt, positive, "a number > 0");
    a.gearbox.efficiency = r.number(
        g, p, "efficiency", 1.0, [](double v) { return v > 0.0 && v <= 1.0; },
        "a number in (0, 1]");
    a.gearbox.backlash_rad = r.number(
        g, p, "backlash_rad", 0.0, [](double v) { return v >= 0.0 && v < 0.5; },
        "a number in [0, 0.5) rad");
  }
  {
    const YAML::Node l = node["load"];
    const std::string p = Reader::join(path, "load");
    if (!l.IsDefined()) r.fail(node, p, "missing; expected a map with inertia_kg_m2");
    r.expect_map(l, p,
                 {"inertia_kg_m2", "viscous_nm_s_per_rad", "coulomb_nm", "static_nm", "source"});
    a.load.inertia_kg_m2 = r.number(l, p, "inertia_kg_m2", std::nullopt, positive, "a number > 0");
    a.load.viscous_nm_s_per_rad =
        r.number(l, p, "viscous_nm_s_per_rad", 0.0, non_negative, "a number >= 0");
    a.load.coulomb_nm = r.number(l, p, "coulomb_nm", 0.0, non_negative, "a number >= 0");
    a.load.static_nm =
        r.number(l, p, "static_nm", a.load.coulomb_nm, non_negative, "a number >= 0");
    if (a.load.static_nm < a.load.coulomb_nm) {
      r.fail(l["static_nm"], Reader::join(p, "static_nm"),
             "expected a breakaway friction >= coulomb_nm (" + std::to_string(a.load.coulomb_nm) +
                 ")");
    }
  }
  if (const YAML::Node h = node["hard_stops"]; h.IsDefined()) {
    const std::string p = Reader::join(path, "hard_stops");
    r.expect_map(h, p, {"min_rad", "max_rad"});
    a.hard_stop.enabled = true;
    a.hard_stop.min_rad = r.number(h, p, "min_rad", std::nullopt, angle, kAngle);
    a.hard_stop.max_rad = r.number(h, p, "max_rad", std::nullopt, angle, kAngle);
    if (!(a.hard_stop.max_rad > a.hard_stop.min_rad)) {
      r.fail(h["max_rad"], Reader::join(p, "max_rad"), "expected a number > min_rad");
    }
  }
  if (const YAML::Node c = node["current_sense"]; c.IsDefined()) {
    const std::string p = Reader::join(path, "current_sense");
    r.expect_map(c, p, {"lsb_a", "range_a", "noise_a", "offset_a"});
    auto& cs = a.current_sense;
    cs.lsb_a = r.number(c, p, "lsb_a", cs.lsb_a, positive, "a number > 0");
    cs.range_a = r.number(c, p, "range_a", cs.range_a, positive, "a number > 0");
    cs.noise_a = r.number(c, p, "noise_a", 0.0, non_negative, "a number >= 0");
    cs.offset_a = r.number(c, p, "offset_a", 0.0, any, "a number");
  }
  {
    const YAML::Node e = node["encoder"];
    const std::string p = Reader::join(path, "encoder");
    if (!e.IsDefined()) r.fail(node, p, "missing; expected a map with counts_per_rev");
    r.expect_map(e, p,
                 {"counts_per_rev", "mount", "index_angle_rad", "noise_rad", "glitch_rate_hz",
                  "glitch_counts"});
    auto& enc = a.encoder;
    enc.counts_per_rev = r.integer(e, p, "counts_per_rev", std::nullopt, 1, 1LL << 32);
    enc.mount = r.choice(e, p, "mount", {"motor", "output"}, 0) == 0 ? EncoderMount::motor
                                                                     : EncoderMount::output;
    enc.index_angle_rad = r.number(e, p, "index_angle_rad", 0.0, angle, kAngle);
    enc.noise_rad = r.number(e, p, "noise_rad", 0.0, non_negative, "a number >= 0");
    enc.glitch_rate_hz = r.number(e, p, "glitch_rate_hz", 0.0, non_negative, "a number >= 0");
    enc.glitch_counts = r.integer(e, p, "glitch_counts", 1, 1, 1 << 20);
  }
  if (const YAML::Node ls = node["limit_switches"]; ls.IsDefined()) {
    const std::string p = Reader::join(path, "limit_switches");
    if (!ls.IsSequence()) r.fail(ls, p, "expected a list of switches, got " + Reader::shown(ls));
    std::size_t i = 0;
    std::set<std::string> names;
    for (const auto& item : ls) {
      const std::string ip = p + "[" + std::to_string(i++) + "]";
      r.expect_map(item, ip, {"name", "position_rad", "trips", "hysteresis_rad"});
      LimitSwitchParams s;
      s.name = r.text(item, ip, "name", std::nullopt);
      if (!names.insert(s.name).second)
        r.fail(item["name"], ip + ".name", "expected a unique name");
      s.position_rad = r.number(item, ip, "position_rad", std::nullopt, angle, kAngle);
      s.side = r.choice(item, ip, "trips", {"above", "below"}, 0) == 0 ? LimitSide::above
                                                                       : LimitSide::below;
      s.hysteresis_rad = r.number(item, ip, "hysteresis_rad", 0.0, non_negative, "a number >= 0");
      if (a.hard_stop.enabled &&
          (s.position_rad < a.hard_stop.min_rad || s.position_rad > a.hard_stop.max_rad)) {
        r.fail(item["position_rad"], ip + ".position_rad",
               "expected a position between the hard stops");
      }
      a.limit_switches.push_back(s);
    }
  }
  a.initial_position_rad = r.number(node, path, "initial_position_rad", 0.0, angle, kAngle);
  if (a.hard_stop.enabled && (a.initial_position_rad < a.hard_stop.min_rad ||
                              a.initial_position_rad > a.hard_stop.max_rad)) {
    r.fail(node["initial_position_rad"], Reader::join(path, "initial_position_rad"),
           "expected a position between the hard stops");
  }
}

void read_vehicle(const Reader& r, const YAML::Node& node, RobotParams& robot) {
  const std::string path = "vehicle";
  auto& v = robot.vehicle;
  if (!node.IsDefined()) {
    v.enabled = false;
    return;
  }
  r.expect_map(node, path,
               {"kinematics", "wheelbase_m", "wheel_radius_m", "steering_axis", "drive_axis",
                "slip", "initial_pose"});
  v.enabled = true;
  v.kinematics = r.choice(node, path, "kinematics", {"bicycle", "tricycle"}, 0) == 0
                     ? VehicleKinematics::bicycle
                     : VehicleKinematics::tricycle;
  v.wheelbase_m = r.number(node, path, "wheelbase_m", std::nullopt, positive, "a number > 0");
  v.wheel_radius_m = r.number(node, path, "wheel_radius_m", std::nullopt, positive, "a number > 0");
  v.steering_axis = r.text(node, path, "steering_axis", v.steering_axis);
  v.drive_axis = r.text(node, path, "drive_axis", v.drive_axis);
  for (const auto* name : {&v.steering_axis, &v.drive_axis}) {
    bool found = false;
    for (const auto& a : robot.axes)
      found = found || a.name == *name;
    if (!found) {
      const char* key = name == &v.steering_axis ? "steering_axis" : "drive_axis";
      r.fail(node[key].IsDefined() ? node[key] : node, Reader::join(path, key),
             "expected the name of an axis under 'axes', got '" + *name + "'");
    }
  }
  if (v.steering_axis == v.drive_axis) {
    r.fail(node, path, "expected different steering and drive axes");
  }
  if (const YAML::Node s = node["slip"]; s.IsDefined()) {
    const std::string p = "vehicle.slip";
    r.expect_map(
        s, p, {"longitudinal_bias", "longitudinal_sigma_sqrt_m", "heading_sigma_rad_per_sqrt_m"});
    v.slip.longitudinal_bias = r.number(
        s, p, "longitudinal_bias", 0.0, [](double x) { return x > -0.5 && x < 0.5; },
        "a fraction in (-0.5, 0.5)");
    v.slip.longitudinal_sigma_sqrt_m =
        r.number(s, p, "longitudinal_sigma_sqrt_m", 0.0, non_negative, "a number >= 0");
    v.slip.heading_sigma_rad_per_sqrt_m =
        r.number(s, p, "heading_sigma_rad_per_sqrt_m", 0.0, non_negative, "a number >= 0");
  }
  if (const YAML::Node p0 = node["initial_pose"]; p0.IsDefined()) {
    const std::string p = "vehicle.initial_pose";
    r.expect_map(p0, p, {"x_m", "z_m", "heading_rad"});
    v.initial_pose.x_m = r.number(p0, p, "x_m", 0.0, position, "a number of metres within +-1e6");
    v.initial_pose.z_m = r.number(p0, p, "z_m", 0.0, position, "a number of metres within +-1e6");
    v.initial_pose.heading_rad = r.number(p0, p, "heading_rad", 0.0, angle, kAngle);
  }
}

RobotParams read_robot(const Reader& r, const YAML::Node& root) {
  RobotParams robot;
  r.expect_map(root, "", {"robot", "simulation", "head", "axes", "vehicle"});
  if (const YAML::Node n = root["robot"]; n.IsDefined()) {
    r.expect_map(n, "robot", {"name", "description"});
    robot.name = r.text(n, "robot", "name", robot.name);
  }
  if (const YAML::Node s = root["simulation"]; s.IsDefined()) {
    r.expect_map(s, "simulation", {"servo_rate_hz", "substeps", "seed"});
    auto& sim = robot.simulation;
    sim.servo_rate_hz = r.number(
        s, "simulation", "servo_rate_hz", sim.servo_rate_hz,
        [](double v) {
          if (!(v >= 1.0 && v <= 1e6)) return false;
          const double ns = 1e9 / v;
          return std::abs(ns - std::round(ns)) < 1e-6;
        },
        "a rate in [1, 1e6] Hz whose period is a whole number of ns");
    sim.substeps =
        static_cast<std::uint32_t>(r.integer(s, "simulation", "substeps", sim.substeps, 1, 1000));
    sim.seed = static_cast<std::uint64_t>(
        r.integer(s, "simulation", "seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  }
  if (const YAML::Node h = root["head"]; h.IsDefined()) {
    r.expect_map(h, "head", {"interocular_m", "height_m"});
    robot.head.interocular_m =
        r.number(h, "head", "interocular_m", robot.head.interocular_m, positive, "a number > 0");
    robot.head.height_m =
        r.number(h, "head", "height_m", robot.head.height_m, positive, "a number > 0");
  }
  const YAML::Node axes = root["axes"];
  if (!axes.IsDefined()) r.fail(root, "axes", "missing; expected a map from axis name to axis");
  if (!axes.IsMap() || axes.size() == 0) {
    r.fail(axes, "axes",
           "expected a non-empty map from axis name to axis, got " + Reader::shown(axes));
  }
  for (const auto& entry : axes) {
    if (!entry.first.IsScalar() || entry.first.Scalar().empty()) {
      r.fail(entry.first, "axes", "expected axis names as keys");
    }
    AxisParams a;
    a.name = entry.first.Scalar();
    for (const auto& other : robot.axes) {
      if (other.name == a.name)
        r.fail(entry.first, "axes." + a.name, "expected a unique axis name");
    }
    read_axis(r, entry.second, "axes." + a.name, a);
    // The last check: the numbers must make an axis that can be integrated.
    try {
      const double substep_s =
          1.0 / (robot.simulation.servo_rate_hz * static_cast<double>(robot.simulation.substeps));
      const Axis probe(a, substep_s, 0);
      static_cast<void>(probe);
    } catch (const std::invalid_argument& e) {
      r.fail(entry.second, "axes." + a.name,
             std::string("expected parameters of a physical axis: ") + e.what());
    }
    robot.axes.push_back(std::move(a));
  }
  read_vehicle(r, root["vehicle"], robot);
  return robot;
}

// yaml-cpp parses nested collections recursively; a hostile file could exhaust the stack. No
// robot description nests more than a handful of levels, so refuse deep nesting up front.
void check_nesting(const Reader& reader, std::string_view text) {
  constexpr std::size_t kMaxBytes = 4U << 20U;
  constexpr int kMaxDepth = 32;
  if (text.size() > kMaxBytes) {
    throw ConfigError(reader.file(), 0, "", "expected a robot description under 4 MiB");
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
      throw ConfigError(reader.file(), line, "",
                        "expected at most " + std::to_string(kMaxDepth) + " levels of nesting");
    }
  }
}

}  // namespace

RobotParams parse_robot_config(std::string_view yaml_text, std::string_view source_name) {
  const Reader reader{std::string(source_name)};
  check_nesting(reader, yaml_text);
  try {
    const YAML::Node root = YAML::Load(std::string(yaml_text));
    if (!root.IsDefined() || root.IsNull()) {
      throw ConfigError(reader.file(), 0, "", "the file is empty; expected a robot description");
    }
    return read_robot(reader, root);
  } catch (const YAML::Exception& e) {
    throw ConfigError(reader.file(), e.mark.is_null() ? 0 : e.mark.line + 1, "",
                      "not valid YAML: " + e.msg);
  }
}

RobotParams load_robot_config(const std::filesystem::path& path) {
  const FileText file = read_file_bounded(path, kMaxYamlFileBytes);
  if (!file.ok) throw ConfigError(path.string(), 0, "", "the robot file " + file.error);
  return parse_robot_config(file.text, path.string());
}

std::filesystem::path default_robot_config_path(const std::filesystem::path& source_dir) {
  return source_dir / "config" / "robot" / "default.yaml";
}

}  // namespace vergence::plant
