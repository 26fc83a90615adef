// The scene: what the simulated robot's cameras, laser and GPS see. World frame W (y up, x left,
// z forward at the start), metres. Loaded from YAML (config/worlds/*.yaml; docs/vision.md has
// the schema).
#pragma once

#include "vergence/world/texture.hpp"

#include <Eigen/Core>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vergence::world {

// A textured rectangle: corner `origin`, edges `u` and `v` (perpendicular). Texture coordinates
// (s, t) in metres run along u and v from the origin.
struct Quad {
  std::string name;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  int texture = 0;          // index into Scene::textures
  double brightness = 1.0;  // multiplies the texture (shading of this face)
};

enum class LandmarkKind { known, obstacle };

// A labelled 3D point: a known landmark (enters the map with zero covariance) or an obstacle
// the robot must steer around (radius_m on the ground).
struct Landmark {
  std::string label;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  LandmarkKind kind = LandmarkKind::known;
  double radius_m = 0.0;
};

// A ground pose of a moving object at a time: (x, z) on the ground, heading as the robot's.
struct TrajectoryPoint {
  double t_s = 0.0;
  double x_m = 0.0;
  double z_m = 0.0;
  double heading_rad = 0.0;
};

// A moving box (pedestrian, car) following a piecewise-linear trajectory; it stands still at
// its first and last poses outside the trajectory's time span.
struct Mover {
  std::string name;
  Eigen::Vector3d size_m{0.5, 1.7, 0.5};  // width (x), height (y), depth (z) in its own frame
  int texture = 0;
  std::vector<TrajectoryPoint> trajectory;
  // Pose at time t: (x, z, heading).
  Eigen::Vector3d pose_at(double t_s) const;
  // Its faces (4 sides and the top) at time t.
  std::vector<Quad> faces_at(double t_s) const;
};

struct Scene {
  std::string name;
  std::string source;        // file it came from
  double background = 20.0;  // grey level where no surface is hit
  std::vector<Texture> textures;
  std::vector<std::string> texture_names;
  std::vector<Quad> quads;  // static surfaces: planes, box faces, targets, buildings
  std::vector<Landmark> landmarks;
  std::vector<Mover> movers;

  const Landmark* find_landmark(const std::string& label) const;
};

// Faces of an axis-aligned-then-yawed box (no bottom face), centre of the base on the ground
// at `base_centre`. Used for boxes, buildings and movers.
std::vector<Quad> box_faces(const std::string& name, const Eigen::Vector3d& base_centre,
                            const Eigen::Vector3d& size_m, double yaw_rad, int texture,
                            double brightness = 1.0);

// Throws WorldError naming the file, the key and what was expected.
Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& yaml_text, const std::string& source);

}  // namespace vergence::world
