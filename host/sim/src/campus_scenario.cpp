#include "vergence/sim/campus.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <initializer_list>
#include <numbers>
#include <span>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "vergence/common/yaml_reader.hpp"

namespace vergence::sim {

using common::nearest_names;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using common::yaml::Range;
using common::yaml::Reader;

// "a list of 2", "a map", "'x'": what was found where a list of a given length was expected.
std::string shown_list(const YAML::Node& n) {
  return n.IsDefined() && n.IsSequence() ? "a list of " + std::to_string(n.size())
                                         : Reader::shown(n);
}

// The keys of the file and of its maps of options: what --set takes too (a map's as "map.key").
constexpr std::array<std::string_view, 21> kTopKeys{"kind",
                                                    "name",
                                                    "description",
                                                    "world",
                                                    "duration_s",
                                                    "scan_period_s",
                                                    "gps_period_s",
                                                    "exchange_period_s",
                                                    "map_every",
                                                    "comm_range_m",
                                                    "generations_per_period",
                                                    "merge_unknown_value",
                                                    "merge_objective",
                                                    "grid",
                                                    "laser",
                                                    "odometry",
                                                    "slam",
                                                    "detection",
                                                    "overtaking",
                                                    "vehicles",
                                                    "datum"};
constexpr std::array<std::string_view, 3> kGridKeys{"width_cells", "height_cells", "resolution_m"};
constexpr std::array<std::string_view, 6> kLaserKeys{"fov_deg",         "resolution_deg",
                                                     "max_range_m",     "range_sigma_m",
                                                     "mount_forward_m", "mount_height_m"};
constexpr std::array<std::string_view, 2> kOdometryKeys{"slip_sigma", "heading_sigma_rad_per_m"};
constexpr std::array<std::string_view, 5> kSlamKeys{"prob_hit", "prob_miss", "occupied_threshold",
                                                    "prior_sigma_xy_m", "prior_sigma_theta_rad"};
constexpr std::array<std::string_view, 4> kDetectionKeys{"radius_m", "match_m",
                                                         "static_margin_cells", "static_after_s"};
constexpr std::array<std::string_view, 4> kOvertakingKeys{"vehicle", "from_s", "to_s",
                                                          "pedestrian"};
constexpr std::array<std::string_view, 3> kDatumKeys{"latitude_deg", "longitude_deg", "altitude_m"};

// The keys of one map of the file, read with their defaults and ranges. A missing key that is
// required is named at its map's line (it has none of its own).
class Section {
 public:
  // `shape` says what the map is in a message; by default "a map {KEYS}".
  Section(const Reader& r, const YAML::Node& map, std::string path,
          std::span<const std::string_view> keys, std::string shape = {})
      : r_(r), map_(map), path_(std::move(path)) {
    if (shape.empty()) {
      for (const std::string_view k : keys)
        shape += (shape.empty() ? "a map {" : ", ") + std::string{k};
      shape += "}";
    }
    r_.expect_map(map_, path_, shape);
    r_.expect_keys_in(map_, path_, keys);
  }
  Section(const Reader& r, const YAML::Node& map, std::string path,
          std::initializer_list<std::string_view> keys, std::string shape = {})
      : Section(r, map, std::move(path),
                std::span<const std::string_view>{keys.begin(), keys.size()}, std::move(shape)) {}

  std::string key(const char* k) const { return Reader::join(path_, k); }
  YAML::Node node(const char* k) const { return map_[k]; }
  const YAML::Node& map() const { return map_; }

  double number(const char* k, double fallback, const Range& range) const {
    const YAML::Node n = map_[k];
    return n ? r_.number(n, key(k), range) : fallback;
  }
  double required_number(const char* k, const Range& range) const {
    const YAML::Node n = map_[k];
    if (!n) r_.fail(map_, key(k), "expected " + range.describe() + ", got nothing");
    return r_.number(n, key(k), range);
  }
  int integer(const char* k, int fallback, int min, int max) const {
    const YAML::Node n = map_[k];
    return n ? static_cast<int>(r_.integer(n, key(k), min, max)) : fallback;
  }
  std::string required_text(const char* k, const std::string& expected) const {
    const YAML::Node n = map_[k];
    if (!n) r_.fail(map_, key(k), "expected " + expected + ", got nothing");
    return r_.text(n, key(k));
  }
  // Free text that may be empty or absent.
  std::string optional_text(const char* k) const {
    const YAML::Node n = map_[k];
    if (!n) return {};
    if (!n.IsScalar()) r_.fail(n, key(k), "expected a string, got " + Reader::shown(n));
    return n.Scalar();
  }

 private:
  const Reader& r_;
  YAML::Node map_;
  std::string path_;
};

CampusVehicle parse_vehicle(const Reader& r, const YAML::Node& n, const std::string& p) {
  const Section v_map{r, n, p, {"name", "size", "gps", "trajectory"}};
  CampusVehicle v;
  v.name = v_map.required_text("name", "a vehicle name");
  if (v.name.size() > 32 ||
      v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    r.fail(n["name"], p + ".name",
           "expected 1 to 32 characters of a-z, 0-9 and _ (it names DDS topics), got " +
               Reader::shown(n["name"]));
  if (const YAML::Node s = n["size"]) {
    if (!s.IsSequence() || s.size() != 3)
      r.fail(s, p + ".size", "expected [width, height, length] in metres, got " + shown_list(s));
    for (std::size_t i = 0; i < 3; ++i)
      v.size_m[static_cast<Eigen::Index>(i)] =
          r.number(s[i], Reader::index(p + ".size", i), Range{0.0, 20.0, true, false});
  }
  const YAML::Node g = n["gps"];
  if (!g) r.fail(n, p + ".gps", "expected a map {bias_x_m, bias_z_m, noise_sigma_m}, got nothing");
  const Section gps{r, g, p + ".gps", {"bias_x_m", "bias_z_m", "noise_sigma_m"}};
  v.gps_bias_x_m = gps.number("bias_x_m", 0.0, Range::between(-100.0, 100.0));
  v.gps_bias_z_m = gps.number("bias_z_m", 0.0, Range::between(-100.0, 100.0));
  v.gps_noise_sigma_m = gps.number("noise_sigma_m", 7.0, Range::between(0.01, 100.0));
  const YAML::Node t = n["trajectory"];
  if (!t || !t.IsSequence() || t.size() < 2)
    r.fail(t ? t : n, p + ".trajectory",
           "expected a list of at least two {t_s, x_m, z_m, heading_rad}, got " + shown_list(t));
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Section point{
        r, t[i], Reader::index(p + ".trajectory", i), {"t_s", "x_m", "z_m", "heading_rad"}};
    world::TrajectoryPoint tp;
    tp.t_s = point.required_number("t_s", Range::between(0.0, 86400.0));
    tp.x_m = point.required_number("x_m", Range::between(-1e5, 1e5));
    tp.z_m = point.required_number("z_m", Range::between(-1e5, 1e5));
    tp.heading_rad = point.number("heading_rad", 0.0, Range::between(-10.0, 10.0));
    if (!v.trajectory.empty() && !(tp.t_s > v.trajectory.back().t_s))
      r.fail(point.node("t_s"), point.key("t_s"),
             "expected a time later than the previous point's (" +
                 Range::format(v.trajectory.back().t_s) + " s), got " +
                 Reader::shown(point.node("t_s")));
    v.trajectory.push_back(tp);
  }
  return v;
}

CampusScenario read_campus_scenario(const Reader& r, const YAML::Node& root,
                                    const std::filesystem::path& file) {
  const Section top{r, root, "", kTopKeys, "a scenario (a YAML map)"};
  if (top.required_text("kind", "cooperative-grid") != "cooperative-grid")
    r.fail(
        root["kind"], "kind",
        "expected cooperative-grid for this kind of scenario, got " + Reader::shown(root["kind"]));
  CampusScenario s;
  s.file = file;
  s.name = top.required_text("name", "a scenario name");
  s.description = top.optional_text("description");
  const std::filesystem::path w = top.required_text("world", "a world file");
  s.world = w.is_absolute() ? w : (file.parent_path() / w).lexically_normal();
  s.world_line = Reader::line_of(root["world"]);
  s.duration_s = top.number("duration_s", s.duration_s, Range::between(1.0, 3600.0));
  s.scan_period_s = top.number("scan_period_s", s.scan_period_s, Range::between(0.01, 1.0));
  s.gps_period_s = top.number("gps_period_s", s.gps_period_s, Range::between(0.01, 10.0));
  s.exchange_period_s =
      top.number("exchange_period_s", s.exchange_period_s, Range::between(0.05, 60.0));
  if (s.exchange_period_s < s.scan_period_s)
    r.fail(root["exchange_period_s"], "exchange_period_s",
           "expected at least scan_period_s (" + Range::format(s.scan_period_s) + "), got " +
               Reader::shown(root["exchange_period_s"]));
  s.map_every = top.integer("map_every", s.map_every, 1, 1000);
  s.comm_range_m = top.number("comm_range_m", s.comm_range_m, Range::between(1.0, 1e4));
  s.generations_per_period =
      top.integer("generations_per_period", s.generations_per_period, 1, 1000);
  s.merge_unknown_value =
      top.number("merge_unknown_value", s.merge_unknown_value, Range::between(0.0, 1.0));
  if (const YAML::Node n = root["merge_objective"]) {
    const std::string kind = top.required_text("merge_objective", "paper or robust");
    if (kind != "paper" && kind != "robust") {
      r.fail(n, "merge_objective", "expected paper or robust, got " + Reader::shown(n));
    }
    s.merge_robust = kind == "robust";
  }
  if (const YAML::Node g = root["grid"]) {
    const Section grid{r, g, "grid", kGridKeys};
    s.grid_width_cells = grid.integer("width_cells", s.grid_width_cells, 16, 4000);
    s.grid_height_cells = grid.integer("height_cells", s.grid_height_cells, 16, 4000);
    s.grid_resolution_m =
        grid.number("resolution_m", s.grid_resolution_m, Range::between(0.02, 2.0));
  }
  if (const YAML::Node l = root["laser"]) {
    const Section laser{r, l, "laser", kLaserKeys};
    s.laser_fov_rad =
        kDeg * laser.number("fov_deg", s.laser_fov_rad / kDeg, Range::between(1.0, 360.0));
    s.laser_resolution_rad = kDeg * laser.number("resolution_deg", s.laser_resolution_rad / kDeg,
                                                 Range::between(0.05, 10.0));
    s.laser_max_range_m =
        laser.number("max_range_m", s.laser_max_range_m, Range::between(1.0, 200.0));
    s.laser_range_sigma_m =
        laser.number("range_sigma_m", s.laser_range_sigma_m, Range::between(0.0, 1.0));
    s.laser_mount_forward_m =
        laser.number("mount_forward_m", s.laser_mount_forward_m, Range::between(-10.0, 10.0));
    s.laser_mount_height_m =
        laser.number("mount_height_m", s.laser_mount_height_m, Range::between(0.05, 5.0));
  }
  if (const YAML::Node o = root["odometry"]) {
    const Section odometry{r, o, "odometry", kOdometryKeys};
    s.odometry_slip_sigma =
        odometry.number("slip_sigma", s.odometry_slip_sigma, Range::between(0.0, 1.0));
    s.odometry_heading_sigma_rad_per_m = odometry.number(
        "heading_sigma_rad_per_m", s.odometry_heading_sigma_rad_per_m, Range::between(0.0, 1.0));
  }
  if (const YAML::Node m = root["slam"]) {
    const Section slam{r, m, "slam", kSlamKeys};
    s.slam_prob_hit = slam.number("prob_hit", s.slam_prob_hit, Range::between(0.51, 0.99));
    s.slam_prob_miss = slam.number("prob_miss", s.slam_prob_miss, Range::between(0.01, 0.49));
    s.slam_occupied_threshold =
        slam.number("occupied_threshold", s.slam_occupied_threshold, Range::between(0.5, 0.99));
    s.slam_prior_sigma_xy_m =
        slam.number("prior_sigma_xy_m", s.slam_prior_sigma_xy_m, Range::between(0.001, 10.0));
    s.slam_prior_sigma_theta_rad = slam.number(
        "prior_sigma_theta_rad", s.slam_prior_sigma_theta_rad, Range::between(0.0001, 3.0));
  }
  if (const YAML::Node d = root["detection"]) {
    const Section detection{r, d, "detection", kDetectionKeys};
    s.detection_static_margin_cells =
        detection.integer("static_margin_cells", s.detection_static_margin_cells, 0, 5);
    s.detection_static_after_s =
        detection.number("static_after_s", s.detection_static_after_s, Range::between(0.0, 60.0));
    s.detection_radius_m =
        detection.number("radius_m", s.detection_radius_m, Range::between(1.0, 200.0));
    s.detection_match_m =
        detection.number("match_m", s.detection_match_m, Range::between(0.05, 10.0));
  }
  if (const YAML::Node d = root["datum"]) {
    const Section datum{r, d, "datum", kDatumKeys};
    s.datum.latitude_deg = datum.required_number("latitude_deg", Range::between(-90.0, 90.0));
    s.datum.longitude_deg = datum.required_number("longitude_deg", Range::between(-180.0, 180.0));
    s.datum.altitude_m =
        datum.number("altitude_m", s.datum.altitude_m, Range::between(-11000.0, 20000.0));
  }
  const YAML::Node vs = root["vehicles"];
  if (!vs || !vs.IsSequence() || vs.size() != 2)
    r.fail(vs ? vs : root, "vehicles",
           "expected a list of exactly two vehicles, got " + shown_list(vs));
  for (std::size_t i = 0; i < vs.size(); ++i)
    s.vehicles.push_back(parse_vehicle(r, vs[i], Reader::index("vehicles", i)));
  if (s.vehicles[0].name == s.vehicles[1].name)
    r.fail(vs[1]["name"], "vehicles[1].name",
           "expected a name other than vehicles[0]'s, got " + Reader::shown(vs[1]["name"]));
  if (const YAML::Node o = root["overtaking"]) {
    const Section overtaking{r, o, "overtaking", kOvertakingKeys};
    s.overtaking_vehicle = overtaking.required_text("vehicle", "the name of one of the vehicles");
    if (s.find_vehicle(s.overtaking_vehicle) == nullptr)
      r.fail(o["vehicle"], "overtaking.vehicle",
             "expected the name of one of the vehicles, " + s.vehicles[0].name + " or " +
                 s.vehicles[1].name + ", got " + Reader::shown(o["vehicle"]));
    s.overtaking_from_s = overtaking.required_number("from_s", Range::between(0.0, 86400.0));
    s.overtaking_to_s = overtaking.required_number("to_s", Range::between(0.0, 86400.0));
    if (!(s.overtaking_to_s > s.overtaking_from_s))
      r.fail(o["to_s"], "overtaking.to_s",
             "expected a time later than from_s (" + Range::format(s.overtaking_from_s) +
                 " s), got " + Reader::shown(o["to_s"]));
    s.overtaking_pedestrian = overtaking.required_text("pedestrian", "a mover of the world");
    s.overtaking_pedestrian_line = Reader::line_of(o["pedestrian"]);
  }
  return s;
}

}  // namespace

world::Mover CampusVehicle::as_mover() const {
  world::Mover m;
  m.name = "vehicle_" + name;
  m.size_m = size_m;
  m.trajectory = trajectory;
  return m;
}

const CampusVehicle* CampusScenario::find_vehicle(const std::string& n) const {
  for (const auto& v : vehicles)
    if (v.name == n) return &v;
  return nullptr;
}

std::vector<std::string> campus_setting_keys() {
  std::vector<std::string> keys;
  for (const std::string_view k : kTopKeys)
    if (k != "kind") keys.emplace_back(k);
  const auto nested = [&keys](std::string_view map, std::span<const std::string_view> names) {
    for (const std::string_view k : names)
      keys.push_back(std::string{map} + "." + std::string{k});
  };
  nested("grid", kGridKeys);
  nested("laser", kLaserKeys);
  nested("odometry", kOdometryKeys);
  nested("slam", kSlamKeys);
  nested("detection", kDetectionKeys);
  nested("overtaking", kOvertakingKeys);
  nested("datum", kDatumKeys);
  return keys;
}

CampusScenario parse_campus_scenario(const std::string& yaml_text,
                                     const std::filesystem::path& file,
                                     const std::vector<scenario::Setting>& settings) {
  CampusScenario out;
  scenario::read_scenario_text(
      yaml_text, file, settings, campus_setting_keys(), "a scenario",
      [&](const Reader& r, const YAML::Node& root) { out = read_campus_scenario(r, root, file); });
  out.settings = settings;
  return out;
}

CampusScenario load_campus_scenario(const std::filesystem::path& file,
                                    const std::vector<scenario::Setting>& settings) {
  return parse_campus_scenario(scenario::read_scenario_file(file), file, settings);
}

world::Scene check_campus_references(const CampusScenario& sc) {
  const auto at = [&](int line) {
    return sc.file.string() + (line > 0 ? ":" + std::to_string(line) : std::string{});
  };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(sc.world, ec)) {
    throw ScenarioError{at(sc.world_line) + ": world: '" + sc.world.string() +
                        "' is not a file (paths are relative to the scenario file)"};
  }
  world::Scene scene = world::load_scene(sc.world.string());
  if (!sc.overtaking_pedestrian.empty()) {
    std::vector<std::string> movers;
    for (const auto& m : scene.movers)
      movers.push_back(m.name);
    if (std::find(movers.begin(), movers.end(), sc.overtaking_pedestrian) == movers.end()) {
      throw ScenarioError{at(sc.overtaking_pedestrian_line) + ": overtaking.pedestrian: '" +
                          sc.overtaking_pedestrian + "' names no mover of the world " +
                          sc.world.string() + " (" +
                          nearest_names(sc.overtaking_pedestrian, movers) + ")"};
    }
  }
  return scene;
}

}  // namespace vergence::sim
