#include "vergence/world/scene.hpp"

#include "vergence/world/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vergence::world {
namespace {

using ::testing::HasSubstr;

const std::string kCorridor = std::string(VERGENCE_SOURCE_DIR) + "/config/worlds/corridor.yaml";

TEST(Scene, LoadsTheDefaultCorridor) {
  const Scene s = load_scene(kCorridor);
  EXPECT_EQ(s.name, "corridor");
  // 12 planes, 2 benches of 5 faces, 3 signs, the 12 markers of the ground-truth row.
  EXPECT_EQ(s.quads.size(), 12u + 10u + 3u + 12u);
  ASSERT_NE(s.find_landmark("bench_1"), nullptr);
  EXPECT_EQ(s.find_landmark("bench_1")->kind, LandmarkKind::obstacle);
  EXPECT_EQ(s.find_landmark("target_a")->kind, LandmarkKind::known);
  EXPECT_EQ(s.find_landmark("nothing"), nullptr);
}

std::string error_of(const std::string& yaml) {
  try {
    parse_scene(yaml, "test.yaml");
  } catch (const WorldError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, ErrorsNameTheFileTheKeyAndWhatWasExpected) {
  const std::string tex = "textures:\n  n: {type: noise}\n";
  std::string e = error_of(tex +
                           "planes:\n  - {texture: n, origin: [0, 0], u: [1, 0, 0], "
                           "v: [0, 1, 0]}\n");
  EXPECT_THAT(e, HasSubstr("test.yaml:4"));
  EXPECT_THAT(e, HasSubstr("planes[0].origin"));
  EXPECT_THAT(e, HasSubstr("a sequence of 3 numbers"));
  e = error_of(tex +
               "planes:\n  - {texture: missing, origin: [0, 0, 0], u: [1, 0, 0], "
               "v: [0, 1, 0]}\n");
  EXPECT_THAT(e, HasSubstr("planes[0].texture"));
  EXPECT_THAT(e, HasSubstr("the name of a texture"));
  e = error_of(tex +
               "planes:\n  - {texture: n, origin: [0, 0, 0], u: [1, 0, 0], "
               "v: [1, 1, 0]}\n");
  EXPECT_THAT(e, HasSubstr("perpendicular"));
  e = error_of("textures:\n  n: {type: fractal}\n");
  EXPECT_THAT(e, HasSubstr("textures.n.type"));
  e = error_of("textures:\n  n: {type: image, path: /nonexistent/poster.jpg}\n");
  EXPECT_THAT(e, HasSubstr("/nonexistent/poster.jpg"));
  EXPECT_THAT(e, HasSubstr("scripts/setup"));
  e = error_of("walls: []\n");
  EXPECT_THAT(e, HasSubstr("'walls'"));
  EXPECT_THAT(e, HasSubstr("one of the keys"));
  e = error_of("planes: [\n");
  EXPECT_THAT(e, HasSubstr("not valid YAML"));
  e = error_of(tex +
               "movers:\n  - {size: [1, 1, 1], texture: n, trajectory: "
               "[{t_s: 1, x_m: 0, z_m: 0}, {t_s: 1, x_m: 1, z_m: 0}]}\n");
  EXPECT_THAT(e, HasSubstr("movers[0].trajectory[1].t_s"));
  e = error_of("landmarks:\n  - {label: a, position: [0, 0, 0], kind: wall}\n");
  EXPECT_THAT(e, HasSubstr("known or obstacle"));
  e = error_of("- just\n- a list\n");
  EXPECT_THAT(e, HasSubstr("a mapping"));
  EXPECT_THROW(load_scene("/nonexistent/world.yaml"), WorldError);
}

TEST(Scene, LoadsTheCampusWithBuildingsARoadAndPedestrians) {
  const Scene s = load_scene(std::string(VERGENCE_SOURCE_DIR) + "/config/worlds/campus.yaml");
  EXPECT_EQ(s.name, "campus");
  int roads = 0;
  int building_faces = 0;
  for (const auto& q : s.quads) {
    if (q.name.rfind("road", 0) == 0) ++roads;
    if (q.name.rfind("building", 0) == 0) ++building_faces;
  }
  EXPECT_GE(roads, 1);
  EXPECT_GE(building_faces, 5 * 6);  // at least six buildings of five faces
  EXPECT_GE(s.movers.size(), 3u);
}

TEST(Scene, ARoadIsAFlatStripOnTheGround) {
  const Scene s = parse_scene(
      "textures:\n  asphalt: {type: uniform}\n"
      "roads:\n  - {name: main, texture: asphalt, from: [0, 0], to: [0, 40], width_m: 6}\n",
      "road.yaml");
  ASSERT_EQ(s.quads.size(), 1u);
  const Quad& q = s.quads[0];
  EXPECT_EQ(q.name, "main");
  EXPECT_NEAR(q.u.norm(), 40.0, 1e-9);
  EXPECT_NEAR(q.v.norm(), 6.0, 1e-9);
  EXPECT_NEAR(q.u.y(), 0.0, 1e-12);
  EXPECT_NEAR(q.v.y(), 0.0, 1e-12);
  // Centred on the line from -> to: x from -3 to 3, z from 0 to 40.
  const Eigen::Vector3d far = q.origin + q.u + q.v;
  EXPECT_NEAR(std::min(q.origin.x(), far.x()), -3.0, 1e-9);
  EXPECT_NEAR(std::max(q.origin.x(), far.x()), 3.0, 1e-9);
  EXPECT_NEAR(std::min(q.origin.z(), far.z()), 0.0, 1e-9);
  EXPECT_NEAR(std::max(q.origin.z(), far.z()), 40.0, 1e-9);
  EXPECT_LT(q.origin.y(), 0.01);
}

TEST(Scene, BadRoadsAreErrorsNamingTheKey) {
  const std::string tex = "textures:\n  a: {type: uniform}\n";
  std::string e = error_of(tex + "roads:\n  - {texture: a, from: [0, 0, 0], to: [0, 4]}\n");
  EXPECT_THAT(e, HasSubstr("test.yaml:4"));
  EXPECT_THAT(e, HasSubstr("roads[0].from"));
  EXPECT_THAT(e, HasSubstr("2 numbers [x, z]"));
  e = error_of(tex + "roads:\n  - {texture: a, from: [1, 2], to: [1, 2]}\n");
  EXPECT_THAT(e, HasSubstr("roads[0].to"));
  EXPECT_THAT(e, HasSubstr("other than 'from'"));
  e = error_of(tex + "roads:\n  - {texture: a, from: [0, 0], to: [0, 4], width_m: -1}\n");
  EXPECT_THAT(e, HasSubstr("roads[0].width_m"));
  EXPECT_THAT(e, HasSubstr("positive"));
  e = error_of(tex + "roads:\n  - {texture: a, from: [0, 0], to: [0, 4], lanes: 2}\n");
  EXPECT_THAT(e, HasSubstr("roads[0].lanes"));
  e = error_of(tex + "roads:\n  - {texture: b, from: [0, 0], to: [0, 4]}\n");
  EXPECT_THAT(e, HasSubstr("roads[0].texture"));
  e = error_of(tex + "roads: {texture: a}\n");
  EXPECT_THAT(e, HasSubstr("'roads'"));
  EXPECT_THAT(e, HasSubstr("a sequence"));
}

TEST(Scene, MoversInterpolateTheirTrajectory) {
  const Scene s = parse_scene(
      "textures:\n  n: {type: noise}\nmovers:\n  - {name: car, size: [1.8, 1.5, 4.0], texture: n,"
      " trajectory: [{t_s: 0, x_m: 0, z_m: 10, heading_rad: 0}, {t_s: 10, x_m: 5, z_m: 10,"
      " heading_rad: 1.0}]}\n",
      "movers.yaml");
  ASSERT_EQ(s.movers.size(), 1u);
  const Eigen::Vector3d p = s.movers[0].pose_at(4.0);
  EXPECT_NEAR(p[0], 2.0, 1e-12);
  EXPECT_NEAR(p[1], 10.0, 1e-12);
  EXPECT_NEAR(p[2], 0.4, 1e-12);
  EXPECT_NEAR(s.movers[0].pose_at(-5.0)[0], 0.0, 1e-12);
  EXPECT_NEAR(s.movers[0].pose_at(50.0)[0], 5.0, 1e-12);
  EXPECT_EQ(s.movers[0].faces_at(0.0).size(), 5u);
}

TEST(Scene, BoxFacesEncloseTheBox) {
  const auto faces = box_faces("b", {1.0, 0.0, 2.0}, {0.4, 0.5, 1.0}, 0.3, 0);
  for (const auto& f : faces) {
    for (const Eigen::Vector3d& c : {f.origin, Eigen::Vector3d(f.origin + f.u + f.v)}) {
      const Eigen::Vector3d d = c - Eigen::Vector3d(1.0, 0.0, 2.0);
      // Rotate back into the box frame (yaw about y, from +z towards +x).
      const double x = std::cos(0.3) * d.x() - std::sin(0.3) * d.z();
      const double z = std::sin(0.3) * d.x() + std::cos(0.3) * d.z();
      EXPECT_LE(std::abs(x), 0.2 + 1e-12);
      EXPECT_LE(std::abs(z), 0.5 + 1e-12);
      EXPECT_GE(d.y(), -1e-12);
      EXPECT_LE(d.y(), 0.5 + 1e-12);
    }
  }
}

}  // namespace
}  // namespace vergence::world
