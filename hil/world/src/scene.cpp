#include "vergence/world/scene.hpp"

#include "vergence/plant/read_file.hpp"
#include "vergence/world/error.hpp"

#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace vergence::world {

Eigen::Vector3d Mover::pose_at(double t_s) const {
  if (trajectory.empty()) return Eigen::Vector3d::Zero();
  const auto as_vec = [](const TrajectoryPoint& p) {
    return Eigen::Vector3d{p.x_m, p.z_m, p.heading_rad};
  };
  if (t_s <= trajectory.front().t_s) return as_vec(trajectory.front());
  if (t_s >= trajectory.back().t_s) return as_vec(trajectory.back());
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const auto& a = trajectory[i - 1];
    const auto& b = trajectory[i];
    if (t_s <= b.t_s) {
      const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
      const double dh = std::remainder(b.heading_rad - a.heading_rad, 2.0 * M_PI);
      return {a.x_m + f * (b.x_m - a.x_m), a.z_m + f * (b.z_m - a.z_m), a.heading_rad + f * dh};
    }
  }
  return as_vec(trajectory.back());
}

std::vector<Quad> Mover::faces_at(double t_s) const {
  const Eigen::Vector3d p = pose_at(t_s);
  return box_faces(name, {p[0], 0.0, p[1]}, size_m, p[2], texture);
}

const Landmark* Scene::find_landmark(const std::string& label) const {
  for (const auto& l : landmarks) {
    if (l.label == label) return &l;
  }
  return nullptr;
}

std::vector<Quad> box_faces(const std::string& name, const Eigen::Vector3d& base_centre,
                            const Eigen::Vector3d& size_m, double yaw_rad, int texture,
                            double brightness) {
  // Box frame: x left, y up, z forward, yawed like a robot heading (from +z towards +x).
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  const Eigen::Vector3d ex{c, 0.0, -s};  // box x axis in W
  const Eigen::Vector3d ez{s, 0.0, c};   // box z axis in W
  const Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d hx = 0.5 * size_m.x() * ex;
  const Eigen::Vector3d hz = 0.5 * size_m.z() * ez;
  const Eigen::Vector3d h = size_m.y() * ey;
  const Eigen::Vector3d b = base_centre;
  std::vector<Quad> f;
  // Sides shaded differently so that edges between faces are visible.
  f.push_back({name + ".front", b + hz - hx, 2.0 * hx, h, texture, brightness});
  f.push_back({name + ".back", b - hz + hx, -2.0 * hx, h, texture, 0.85 * brightness});
  f.push_back({name + ".left", b + hx + hz, -2.0 * hz, h, texture, 0.92 * brightness});
  f.push_back({name + ".right", b - hx - hz, 2.0 * hz, h, texture, 0.78 * brightness});
  f.push_back({name + ".top", b + h - hx - hz, 2.0 * hx, 2.0 * hz, texture, 1.08 * brightness});
  return f;
}

namespace {

// Parsing context: the file and the key path, for error messages.
struct Ctx {
  const std::string& source;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& expected) const {
    std::string where = source;
    if (n.IsDefined() && n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
    throw WorldError(where + ": key '" + key + "': expected " + expected);
  }
};

void check_keys(const Ctx& c, const YAML::Node& n, const std::string& path,
                const std::set<std::string>& allowed) {
  if (!n.IsMap()) c.fail(n, path, "a mapping");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (allowed.count(k) == 0) {
      std::string list;
      for (const auto& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      c.fail(kv.first, path.empty() ? k : path + "." + k, "one of the keys " + list);
    }
  }
}

double number(const Ctx& c, const YAML::Node& n, const std::string& path) {
  if (!n.IsDefined() || !n.IsScalar()) c.fail(n, path, "a number");
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) c.fail(n, path, "a number");
  return v;
}

double number_or(const Ctx& c, const YAML::Node& parent, const std::string& key,
                 const std::string& path, double fallback) {
  const YAML::Node n = parent[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return number(c, n, path + "." + key);
}

double positive_or(const Ctx& c, const YAML::Node& parent, const std::string& key,
                   const std::string& path, double fallback) {
  const double v = number_or(c, parent, key, path, fallback);
  if (!(v > 0.0)) c.fail(parent[key], path + "." + key, "a positive number");
  return v;
}

std::string text(const Ctx& c, const YAML::Node& n, const std::string& path) {
  if (!n.IsDefined() || !n.IsScalar()) c.fail(n, path, "a string");
  return n.Scalar();
}

std::string text_or(const Ctx& c, const YAML::Node& parent, const std::string& key,
                    const std::string& path, const std::string& fallback) {
  const YAML::Node n = parent[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return text(c, n, path + "." + key);
}

Eigen::Vector3d vec3(const Ctx& c, const YAML::Node& n, const std::string& path) {
  if (!n.IsDefined() || !n.IsSequence() || n.size() != 3) {
    c.fail(n, path, "a sequence of 3 numbers [x, y, z] in metres");
  }
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    v[static_cast<Eigen::Index>(i)] = number(c, n[i], path + "[" + std::to_string(i) + "]");
  }
  return v;
}

Eigen::Vector2d ground_point(const Ctx& c, const YAML::Node& n, const std::string& path) {
  if (!n.IsDefined() || !n.IsSequence() || n.size() != 2) {
    c.fail(n, path, "a sequence of 2 numbers [x, z] in metres (a point on the ground)");
  }
  return {number(c, n[0], path + "[0]"), number(c, n[1], path + "[1]")};
}

// Roads lie just above the floor so that a floor plane under them does not fight them in depth.
constexpr double kRoadHeightM = 0.005;

const YAML::Node list(const Ctx& c, const YAML::Node& root, const std::string& key) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Sequence);
  if (!n.IsSequence()) c.fail(n, key, "a sequence");
  return n;
}

TextureSpec parse_texture(const Ctx& c, const YAML::Node& n, const std::string& path) {
  check_keys(c, n, path,
             {"type", "tile_m", "texels_per_m", "seed", "mean", "contrast", "feature_m", "path"});
  TextureSpec t;
  const std::string type = text(c, n["type"], path + ".type");
  if (type == "noise") {
    t.kind = TextureSpec::Kind::noise;
  } else if (type == "checker") {
    t.kind = TextureSpec::Kind::checker;
  } else if (type == "bricks") {
    t.kind = TextureSpec::Kind::bricks;
  } else if (type == "uniform") {
    t.kind = TextureSpec::Kind::uniform;
  } else if (type == "image") {
    t.kind = TextureSpec::Kind::image;
    t.path = text(c, n["path"], path + ".path");
  } else {
    c.fail(n["type"], path + ".type", "one of noise, checker, bricks, uniform, image");
  }
  t.tile_m = positive_or(c, n, "tile_m", path, t.tile_m);
  t.texels_per_m = positive_or(c, n, "texels_per_m", path, t.texels_per_m);
  if (t.tile_m * t.texels_per_m > 4096.0) {
    c.fail(n["texels_per_m"], path + ".texels_per_m", "tile_m * texels_per_m <= 4096");
  }
  const double seed = number_or(c, n, "seed", path, 1.0);
  if (seed < 0.0 || seed > 4294967295.0 || seed != std::floor(seed)) {
    c.fail(n["seed"], path + ".seed", "an integer 0..4294967295");
  }
  t.seed = static_cast<std::uint32_t>(seed);
  t.mean = number_or(c, n, "mean", path, t.mean);
  t.contrast = number_or(c, n, "contrast", path, t.contrast);
  t.feature_m = positive_or(c, n, "feature_m", path, t.feature_m);
  if (t.feature_m > t.tile_m) c.fail(n["feature_m"], path + ".feature_m", "at most tile_m");
  return t;
}

int texture_index(const Ctx& c, const Scene& s, const YAML::Node& parent, const std::string& path) {
  const std::string name = text(c, parent["texture"], path + ".texture");
  for (std::size_t i = 0; i < s.texture_names.size(); ++i) {
    if (s.texture_names[i] == name) return static_cast<int>(i);
  }
  c.fail(parent["texture"], path + ".texture", "the name of a texture under 'textures'");
}

std::vector<TrajectoryPoint> parse_trajectory(const Ctx& c, const YAML::Node& n,
                                              const std::string& path) {
  if (!n.IsDefined() || !n.IsSequence() || n.size() == 0) {
    c.fail(n, path, "a non-empty sequence of {t_s, x_m, z_m, heading_rad}");
  }
  std::vector<TrajectoryPoint> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    const YAML::Node e = n[i];
    check_keys(c, e, p, {"t_s", "x_m", "z_m", "heading_rad"});
    TrajectoryPoint tp;
    tp.t_s = number(c, e["t_s"], p + ".t_s");
    tp.x_m = number(c, e["x_m"], p + ".x_m");
    tp.z_m = number(c, e["z_m"], p + ".z_m");
    tp.heading_rad = number_or(c, e, "heading_rad", p, 0.0);
    if (!out.empty() && !(tp.t_s > out.back().t_s)) {
      c.fail(e["t_s"], p + ".t_s", "a time later than the previous point's");
    }
    out.push_back(tp);
  }
  return out;
}

}  // namespace

Scene parse_scene(const std::string& yaml_text, const std::string& source) {
  const Ctx c{source};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                     ")");
  }
  Scene s;
  s.source = source;
  try {
    if (!root.IsMap()) c.fail(root, "(top level)", "a mapping with planes, boxes, ...");
    check_keys(c, root, "",
               {"name", "background", "textures", "planes", "boxes", "buildings", "roads",
                "targets", "landmarks", "movers"});
    s.name = text_or(c, root, "name", "", "unnamed");
    s.background = number_or(c, root, "background", "", s.background);
    // Built-in texture for artificial targets: a sharp 2x2 checker, 4 cm squares.
    {
      TextureSpec t;
      t.kind = TextureSpec::Kind::checker;
      t.tile_m = 0.08;
      t.texels_per_m = 800.0;
      t.mean = 128.0;
      t.contrast = 100.0;
      s.textures.push_back(Texture::make(t, source + ": built-in target"));
      s.texture_names.push_back("target");
    }
    const YAML::Node tex = root["textures"];
    if (tex.IsDefined() && !tex.IsNull()) {
      if (!tex.IsMap()) c.fail(tex, "textures", "a mapping from names to textures");
      for (const auto& kv : tex) {
        const std::string name = kv.first.Scalar();
        const std::string path = "textures." + name;
        for (const auto& existing : s.texture_names) {
          if (existing == name) c.fail(kv.first, path, "a texture name not used before");
        }
        s.textures.push_back(
            Texture::make(parse_texture(c, kv.second, path), source + ": " + path));
        s.texture_names.push_back(name);
      }
    }
    const YAML::Node planes = list(c, root, "planes");
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const std::string p = "planes[" + std::to_string(i) + "]";
      const YAML::Node n = planes[i];
      check_keys(c, n, p, {"name", "texture", "origin", "u", "v", "brightness"});
      Quad q;
      q.name = text_or(c, n, "name", p, p);
      q.origin = vec3(c, n["origin"], p + ".origin");
      q.u = vec3(c, n["u"], p + ".u");
      q.v = vec3(c, n["v"], p + ".v");
      q.texture = texture_index(c, s, n, p);
      q.brightness = number_or(c, n, "brightness", p, 1.0);
      if (q.u.norm() < 1e-6 || q.v.norm() < 1e-6) c.fail(n["u"], p + ".u", "non-zero edges");
      if (std::abs(q.u.normalized().dot(q.v.normalized())) > 1e-3) {
        c.fail(n["v"], p + ".v", "an edge perpendicular to u (rectangles only)");
      }
      s.quads.push_back(q);
    }
    for (const std::string key : {"boxes", "buildings"}) {
      const YAML::Node boxes = list(c, root, key);
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        const std::string p = key + "[" + std::to_string(i) + "]";
        const YAML::Node n = boxes[i];
        check_keys(c, n, p, {"name", "texture", "base", "size", "yaw_rad", "brightness"});
        const Eigen::Vector3d size = vec3(c, n["size"], p + ".size");
        if (size.minCoeff() <= 0.0) c.fail(n["size"], p + ".size", "positive sizes");
        const auto faces =
            box_faces(text_or(c, n, "name", p, p), vec3(c, n["base"], p + ".base"), size,
                      number_or(c, n, "yaw_rad", p, 0.0), texture_index(c, s, n, p),
                      number_or(c, n, "brightness", p, 1.0));
        s.quads.insert(s.quads.end(), faces.begin(), faces.end());
      }
    }
    // Roads: flat strips on the ground (a texture for the cameras; the laser's plane does not
    // cross them), from one ground point (x, z) to another, width_m across.
    const YAML::Node roads = list(c, root, "roads");
    for (std::size_t i = 0; i < roads.size(); ++i) {
      const std::string p = "roads[" + std::to_string(i) + "]";
      const YAML::Node n = roads[i];
      check_keys(c, n, p, {"name", "texture", "from", "to", "width_m", "brightness"});
      const Eigen::Vector2d from = ground_point(c, n["from"], p + ".from");
      const Eigen::Vector2d to = ground_point(c, n["to"], p + ".to");
      if ((to - from).norm() < 1e-3) c.fail(n["to"], p + ".to", "a point other than 'from'");
      const double width = positive_or(c, n, "width_m", p, 6.0);
      const Eigen::Vector2d along = to - from;
      // Across the road, to the left of the direction from -> to (x is left in W).
      const Eigen::Vector2d across = Eigen::Vector2d{along.y(), -along.x()}.normalized() * width;
      Quad q;
      q.name = text_or(c, n, "name", p, p);
      q.origin = {from.x() - 0.5 * across.x(), kRoadHeightM, from.y() - 0.5 * across.y()};
      q.u = {along.x(), 0.0, along.y()};
      q.v = {across.x(), 0.0, across.y()};
      q.texture = texture_index(c, s, n, p);
      q.brightness = number_or(c, n, "brightness", p, 1.0);
      s.quads.push_back(q);
    }
    const YAML::Node targets = list(c, root, "targets");
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const std::string p = "targets[" + std::to_string(i) + "]";
      const YAML::Node n = targets[i];
      check_keys(c, n, p, {"name", "centre", "facing", "size_m", "texture"});
      const Eigen::Vector3d centre = vec3(c, n["centre"], p + ".centre");
      Eigen::Vector3d facing = vec3(c, n["facing"], p + ".facing");
      if (facing.norm() < 1e-6) c.fail(n["facing"], p + ".facing", "a non-zero direction");
      facing.normalize();
      const double size = positive_or(c, n, "size_m", p, 0.08);
      Eigen::Vector3d up = Eigen::Vector3d::UnitY();
      if (std::abs(facing.dot(up)) > 0.99) up = Eigen::Vector3d::UnitZ();
      // Seen from the front (along -facing), u runs to the viewer's right and v upwards.
      const Eigen::Vector3d u = facing.cross(up).normalized() * -size;
      const Eigen::Vector3d v = facing.cross(u.normalized()).normalized() * size;
      Quad q;
      q.name = text_or(c, n, "name", p, p);
      q.origin = centre - 0.5 * u - 0.5 * v;
      q.u = u;
      q.v = v;
      q.texture = n["texture"].IsDefined() ? texture_index(c, s, n, p) : 0;
      s.quads.push_back(q);
    }
    const YAML::Node landmarks = list(c, root, "landmarks");
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      const std::string p = "landmarks[" + std::to_string(i) + "]";
      const YAML::Node n = landmarks[i];
      check_keys(c, n, p, {"label", "position", "kind", "radius_m"});
      Landmark l;
      l.label = text(c, n["label"], p + ".label");
      if (s.find_landmark(l.label) != nullptr) c.fail(n["label"], p + ".label", "a unique label");
      l.position = vec3(c, n["position"], p + ".position");
      const std::string kind = text_or(c, n, "kind", p, "known");
      if (kind == "known") {
        l.kind = LandmarkKind::known;
      } else if (kind == "obstacle") {
        l.kind = LandmarkKind::obstacle;
      } else {
        c.fail(n["kind"], p + ".kind", "known or obstacle");
      }
      l.radius_m = number_or(c, n, "radius_m", p, 0.0);
      if (l.radius_m < 0.0) c.fail(n["radius_m"], p + ".radius_m", "a radius >= 0");
      s.landmarks.push_back(l);
    }
    const YAML::Node movers = list(c, root, "movers");
    for (std::size_t i = 0; i < movers.size(); ++i) {
      const std::string p = "movers[" + std::to_string(i) + "]";
      const YAML::Node n = movers[i];
      check_keys(c, n, p, {"name", "size", "texture", "trajectory"});
      Mover m;
      m.name = text_or(c, n, "name", p, p);
      m.size_m = vec3(c, n["size"], p + ".size");
      if (m.size_m.minCoeff() <= 0.0) c.fail(n["size"], p + ".size", "positive sizes");
      m.texture = texture_index(c, s, n, p);
      m.trajectory = parse_trajectory(c, n["trajectory"], p + ".trajectory");
      s.movers.push_back(m);
    }
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return s;
}

Scene load_scene(const std::string& path) {
  const plant::FileText file = plant::read_file_bounded(path, plant::kMaxYamlFileBytes);
  if (!file.ok) throw WorldError(path + ": the world file " + file.error);
  return parse_scene(file.text, path);
}

}  // namespace vergence::world
