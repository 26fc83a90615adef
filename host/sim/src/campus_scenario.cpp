#include "vergence/sim/campus.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

namespace vergence::sim {

using app::nearest_names;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError{source_ + ": " + key + ": " + what};
  }
  void keys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) {
    if (!n.IsMap()) fail(path, "must be a map");
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.contains(k)) {
        std::string list;
        for (const auto& a : allowed)
          list += (list.empty() ? "" : ", ") + a;
        fail(path.empty() ? k : path + "." + k, "unknown key (expected one of " + list + ")");
      }
    }
  }
  double number(const YAML::Node& parent, const char* key, const std::string& path, double fallback,
                double min, double max) const {
    const YAML::Node n = parent[key];
    const std::string where = path.empty() ? key : path + "." + key;
    if (!n) return fallback;
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(where, "must be a number");
    if (!std::isfinite(v) || v < min || v > max) {
      std::ostringstream s;
      s << "must be a number in [" << min << ", " << max << "]";
      fail(where, s.str());
    }
    return v;
  }
  double required_number(const YAML::Node& parent, const char* key, const std::string& path,
                         double min, double max) const {
    if (!parent[key]) fail(path.empty() ? key : path + "." + key, "missing");
    return number(parent, key, path, 0.0, min, max);
  }
  std::string text(const YAML::Node& parent, const char* key, const std::string& path,
                   bool required) const {
    const YAML::Node n = parent[key];
    const std::string where = path.empty() ? key : path + "." + key;
    if (!n) {
      if (required) fail(where, "missing");
      return {};
    }
    if (!n.IsScalar()) fail(where, "must be a string");
    return n.as<std::string>();
  }

 private:
  std::string source_;
};

CampusVehicle parse_vehicle(Reader& r, const YAML::Node& n, const std::string& p) {
  r.keys(n, p, {"name", "size", "gps", "trajectory"});
  CampusVehicle v;
  v.name = r.text(n, "name", p, true);
  if (v.name.empty() || v.name.size() > 32 ||
      v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    r.fail(p + ".name", "must be 1 to 32 characters of a-z, 0-9 and _ (it names DDS topics)");
  if (const YAML::Node s = n["size"]) {
    if (!s.IsSequence() || s.size() != 3)
      r.fail(p + ".size", "must be [width, height, length] in metres");
    for (std::size_t i = 0; i < 3; ++i) {
      double d = 0.0;
      if (!s[i].IsScalar() || !YAML::convert<double>::decode(s[i], d) || !std::isfinite(d) ||
          d <= 0.0 || d > 20.0)
        r.fail(p + ".size", "must be [width, height, length], each in (0, 20] m");
      v.size_m[static_cast<Eigen::Index>(i)] = d;
    }
  }
  const YAML::Node g = n["gps"];
  if (!g) r.fail(p + ".gps", "missing (bias_x_m, bias_z_m, noise_sigma_m)");
  r.keys(g, p + ".gps", {"bias_x_m", "bias_z_m", "noise_sigma_m"});
  v.gps_bias_x_m = r.number(g, "bias_x_m", p + ".gps", 0.0, -100.0, 100.0);
  v.gps_bias_z_m = r.number(g, "bias_z_m", p + ".gps", 0.0, -100.0, 100.0);
  v.gps_noise_sigma_m = r.number(g, "noise_sigma_m", p + ".gps", 7.0, 0.01, 100.0);
  const YAML::Node t = n["trajectory"];
  if (!t || !t.IsSequence() || t.size() < 2)
    r.fail(p + ".trajectory", "must be a list of at least two {t_s, x_m, z_m, heading_rad}");
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string q = p + ".trajectory[" + std::to_string(i) + "]";
    r.keys(t[i], q, {"t_s", "x_m", "z_m", "heading_rad"});
    world::TrajectoryPoint tp;
    tp.t_s = r.required_number(t[i], "t_s", q, 0.0, 86400.0);
    tp.x_m = r.required_number(t[i], "x_m", q, -1e5, 1e5);
    tp.z_m = r.required_number(t[i], "z_m", q, -1e5, 1e5);
    tp.heading_rad = r.number(t[i], "heading_rad", q, 0.0, -10.0, 10.0);
    if (!v.trajectory.empty() && !(tp.t_s > v.trajectory.back().t_s))
      r.fail(q + ".t_s", "must be later than the previous point's");
    v.trajectory.push_back(tp);
  }
  return v;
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

CampusScenario parse_campus_scenario(const std::string& yaml_text,
                                     const std::filesystem::path& file) {
  const std::string source = file.string();
  if (yaml_text.size() > (1U << 20))
    throw ScenarioError{source + ": larger than 1 MiB; a scenario file is a few lines"};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError{source + ": not valid YAML: " + e.what()};
  }
  Reader r{source};
  try {
    if (!root.IsMap()) throw ScenarioError{source + ": a scenario is a YAML map"};
    r.keys(root, "",
           {"kind", "name", "description", "world", "duration_s", "scan_period_s", "gps_period_s",
            "exchange_period_s", "map_every", "comm_range_m", "generations_per_period",
            "merge_unknown_value", "grid", "laser", "odometry", "slam", "detection", "overtaking",
            "vehicles"});
    if (r.text(root, "kind", "", true) != "cooperative-grid")
      r.fail("kind", "must be 'cooperative-grid' for this kind of scenario");
    CampusScenario s;
    s.file = file;
    s.name = r.text(root, "name", "", true);
    s.description = r.text(root, "description", "", false);
    const std::filesystem::path w = r.text(root, "world", "", true);
    s.world = w.is_absolute() ? w : (file.parent_path() / w).lexically_normal();
    s.world_line = root["world"].Mark().is_null() ? 0 : root["world"].Mark().line + 1;
    s.duration_s = r.number(root, "duration_s", "", s.duration_s, 1.0, 3600.0);
    s.scan_period_s = r.number(root, "scan_period_s", "", s.scan_period_s, 0.01, 1.0);
    s.gps_period_s = r.number(root, "gps_period_s", "", s.gps_period_s, 0.01, 10.0);
    s.exchange_period_s = r.number(root, "exchange_period_s", "", s.exchange_period_s, 0.05, 60.0);
    if (s.exchange_period_s < s.scan_period_s)
      r.fail("exchange_period_s", "must be at least scan_period_s");
    s.map_every = static_cast<int>(r.number(root, "map_every", "", s.map_every, 1, 1000));
    s.comm_range_m = r.number(root, "comm_range_m", "", s.comm_range_m, 1.0, 1e4);
    s.generations_per_period = static_cast<int>(
        r.number(root, "generations_per_period", "", s.generations_per_period, 1, 1000));
    s.merge_unknown_value =
        r.number(root, "merge_unknown_value", "", s.merge_unknown_value, 0.0, 1.0);
    if (const YAML::Node g = root["grid"]) {
      r.keys(g, "grid", {"width_cells", "height_cells", "resolution_m"});
      s.grid_width_cells =
          static_cast<int>(r.number(g, "width_cells", "grid", s.grid_width_cells, 16, 4000));
      s.grid_height_cells =
          static_cast<int>(r.number(g, "height_cells", "grid", s.grid_height_cells, 16, 4000));
      s.grid_resolution_m = r.number(g, "resolution_m", "grid", s.grid_resolution_m, 0.02, 2.0);
    }
    if (const YAML::Node l = root["laser"]) {
      r.keys(l, "laser",
             {"fov_deg", "resolution_deg", "max_range_m", "range_sigma_m", "mount_forward_m",
              "mount_height_m"});
      s.laser_fov_rad = kDeg * r.number(l, "fov_deg", "laser", s.laser_fov_rad / kDeg, 1, 360);
      s.laser_resolution_rad =
          kDeg * r.number(l, "resolution_deg", "laser", s.laser_resolution_rad / kDeg, 0.05, 10);
      s.laser_max_range_m = r.number(l, "max_range_m", "laser", s.laser_max_range_m, 1, 200);
      s.laser_range_sigma_m =
          r.number(l, "range_sigma_m", "laser", s.laser_range_sigma_m, 0.0, 1.0);
      s.laser_mount_forward_m =
          r.number(l, "mount_forward_m", "laser", s.laser_mount_forward_m, -10, 10);
      s.laser_mount_height_m =
          r.number(l, "mount_height_m", "laser", s.laser_mount_height_m, 0.05, 5);
    }
    if (const YAML::Node o = root["odometry"]) {
      r.keys(o, "odometry", {"slip_sigma", "heading_sigma_rad_per_m"});
      s.odometry_slip_sigma = r.number(o, "slip_sigma", "odometry", s.odometry_slip_sigma, 0, 1);
      s.odometry_heading_sigma_rad_per_m = r.number(o, "heading_sigma_rad_per_m", "odometry",
                                                    s.odometry_heading_sigma_rad_per_m, 0, 1);
    }
    if (const YAML::Node m = root["slam"]) {
      r.keys(m, "slam",
             {"prob_hit", "prob_miss", "occupied_threshold", "prior_sigma_xy_m",
              "prior_sigma_theta_rad"});
      s.slam_prob_hit = r.number(m, "prob_hit", "slam", s.slam_prob_hit, 0.51, 0.99);
      s.slam_prob_miss = r.number(m, "prob_miss", "slam", s.slam_prob_miss, 0.01, 0.49);
      s.slam_occupied_threshold =
          r.number(m, "occupied_threshold", "slam", s.slam_occupied_threshold, 0.5, 0.99);
      s.slam_prior_sigma_xy_m =
          r.number(m, "prior_sigma_xy_m", "slam", s.slam_prior_sigma_xy_m, 0.001, 10);
      s.slam_prior_sigma_theta_rad =
          r.number(m, "prior_sigma_theta_rad", "slam", s.slam_prior_sigma_theta_rad, 0.0001, 3);
    }
    if (const YAML::Node d = root["detection"]) {
      r.keys(d, "detection", {"radius_m", "match_m", "static_margin_cells"});
      s.detection_static_margin_cells = static_cast<int>(
          r.number(d, "static_margin_cells", "detection", s.detection_static_margin_cells, 0, 5));
      s.detection_radius_m = r.number(d, "radius_m", "detection", s.detection_radius_m, 1, 200);
      s.detection_match_m = r.number(d, "match_m", "detection", s.detection_match_m, 0.05, 10);
    }
    const YAML::Node vs = root["vehicles"];
    if (!vs || !vs.IsSequence() || vs.size() != 2)
      r.fail("vehicles", "must be a list of exactly two vehicles");
    for (std::size_t i = 0; i < vs.size(); ++i)
      s.vehicles.push_back(parse_vehicle(r, vs[i], "vehicles[" + std::to_string(i) + "]"));
    if (s.vehicles[0].name == s.vehicles[1].name)
      r.fail("vehicles[1].name", "must differ from vehicles[0].name");
    if (const YAML::Node o = root["overtaking"]) {
      r.keys(o, "overtaking", {"vehicle", "from_s", "to_s", "pedestrian"});
      s.overtaking_vehicle = r.text(o, "vehicle", "overtaking", true);
      if (s.find_vehicle(s.overtaking_vehicle) == nullptr)
        r.fail("overtaking.vehicle", "must name one of the vehicles");
      s.overtaking_from_s = r.required_number(o, "from_s", "overtaking", 0, 86400);
      s.overtaking_to_s = r.required_number(o, "to_s", "overtaking", 0, 86400);
      if (!(s.overtaking_to_s > s.overtaking_from_s))
        r.fail("overtaking.to_s", "must be later than from_s");
      s.overtaking_pedestrian = r.text(o, "pedestrian", "overtaking", true);
      s.overtaking_pedestrian_line = o["pedestrian"].Mark().line + 1;
    }
    return s;
  } catch (const YAML::Exception& e) {
    throw ScenarioError{source + ": " + e.what()};
  }
}

CampusScenario load_campus_scenario(const std::filesystem::path& file) {
  return parse_campus_scenario(app::read_scenario_file(file), file);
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
