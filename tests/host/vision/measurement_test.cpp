// The front end on rendered scenes: acquisition, fixation and measurement of features whose
// true 3D positions the renderer knows, through the simulated camera source.
#include "vergence/vision/measurement.hpp"

#include "sim_camera_source.hpp"
#include "vergence/world/renderer.hpp"

#include <gtest/gtest.h>

namespace vergence::vision {
namespace {

const std::string kHead = std::string(VERGENCE_SOURCE_DIR) + "/config/robot/head-geometry.yaml";

// A wall 3 m ahead (z = 3), textured with fine noise, and a floor.
const char* kWallScene = R"(
name: wall
textures:
  fine: {type: noise, tile_m: 2.0, texels_per_m: 400, feature_m: 0.06, mean: 128, contrast: 40, seed: 5}
  floor: {type: checker, tile_m: 1.0, texels_per_m: 64, mean: 100, contrast: 20}
planes:
  - {name: wall, texture: fine, origin: [3, 0, 3], u: [-6, 0, 0], v: [0, 3, 0]}
  - {name: floor, texture: floor, origin: [3, 0, -1], u: [-6, 0, 0], v: [0, 0, 4]}
)";

struct Fixture : ::testing::Test {
  world::Scene scene = world::parse_scene(kWallScene, "wall.yaml");
  world::HeadRig rig = world::load_head_rig(kHead);
  HeadModel head = load_head_model(kHead);
  world::Renderer renderer{scene, [] {
                             world::RenderOptions o;
                             o.noise_sigma = 2.0;
                             return o;
                           }()};
  testing::SimCameraSource camera{renderer, rig, {}, [](double) { return common::HeadAngles{}; }};
  FrontEndOptions opts;

  // The true 3D point (robot frame) seen at a left-image pixel: cast through the true rig and
  // read the renderer's depth buffer.
  Eigen::Vector3d true_point(const common::HeadAngles& q, const Eigen::Vector2d& px,
                             const world::GroundPose& robot) {
    const world::RigJoints rq{q.pan_rad, q.elevation_rad, q.vergence_left_rad,
                              q.vergence_right_rad};
    const Eigen::Isometry3d cam_robot = rig.left_in_robot(rq);
    renderer.render(robot.transform() * cam_robot, rig.left, 0.0);
    const double z = static_cast<double>(renderer.last_depth().at<float>(
        static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x()))));
    const Eigen::Vector2d xn = head.left.undistort_pixel(px);
    return cam_robot * Eigen::Vector3d(z * xn.x(), z * xn.y(), z);
  }

  AcquireResult acquire(const StereoFrame& f) {
    return acquire_feature(
        head, f, central_region({640, 480}, 0.5),
        [&](const common::HeadAngles& q) { return camera.expose(q, 0.0); }, opts);
  }
};

TEST_F(Fixture, AcquiredFeatureIsMeasuredWithinItsStatedNoise) {
  const common::HeadAngles start{0.0, 0.0, 0.03, 0.03};
  const StereoFrame f = camera.expose(start, 0.0);
  const AcquireResult r = acquire(f);
  ASSERT_TRUE(r.ok()) << to_string(r.failure);
  EXPECT_TRUE(r.feature.converged);
  EXPECT_LE(r.feature.iterations, 4);
  // The feature is the surface point under the patch centre in the first left image.
  const Eigen::Vector3d truth = true_point(start, r.feature.first_left_px, {});
  EXPECT_NEAR(truth.z(), 3.0, 1e-3);  // on the wall
  const IdealAngles ta = ideal_angles(truth - head_centre(head.geometry), 0.18);
  const IdealMeasurement& m = r.feature.measurement;
  // The first detection is at integer pixels: allow its half-pixel on top of the 3 sigma.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(m.angles.vector()[i] - ta.vector()[i]),
              3.0 * m.sigma_rad[i] + (i == 2 ? 1e-4 : 1e-3))
        << "component " << i << " sigma " << m.sigma_rad[i];
  }
  EXPECT_GT(m.sigma_rad.minCoeff(), 0.0);
  // The head fixates: vergence near atan(I/2 / range).
  EXPECT_NEAR(r.feature.fixation.vergence_left_rad,
              std::atan(0.09 / (truth - head_centre(head.geometry)).norm()), 0.01);
}

TEST_F(Fixture, KnownFeatureIsMeasuredInsideTheEllipsesOfS) {
  const StereoFrame f = camera.expose({0.0, 0.0, 0.03, 0.03}, 0.0);
  const AcquireResult r = acquire(f);
  ASSERT_TRUE(r.ok());
  const Eigen::Vector3d truth = true_point(f.joints, r.feature.first_left_px, {});
  // Move the robot back 0.4 m and to the side; predict with the truth, measure, compare.
  int measured = 0;
  for (const world::GroundPose& pose :
       {world::GroundPose{0.3, -0.4, 0.1}, world::GroundPose{-0.4, 0.3, -0.15},
        world::GroundPose{0.0, 0.6, 0.0}}) {
    camera.set_robot(pose);
    const Eigen::Isometry3d robot_from_world = pose.transform().inverse();
    const Eigen::Vector3d p = robot_from_world * truth;  // truth was in the start robot frame
    const common::HeadAngles q = fixate(head.geometry, p);
    const StereoFrame g = camera.expose(q, 0.0);
    const IdealAngles predicted = ideal_angles(p - head_centre(head.geometry), 0.18);
    const Eigen::Matrix3d S = Eigen::Vector3d(2.5e-5, 2.5e-5, 1e-6).asDiagonal();
    const auto e = project_innovation(head, g.joints, predicted, S);
    ASSERT_TRUE(e.has_value());
    const FeatureMeasurement m = measure_feature(head, g, r.feature.patch, *e, opts);
    ASSERT_TRUE(m.ok()) << to_string(m.failure) << " at z " << pose.z_m;
    ++measured;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(m.measurement.angles.vector()[i] - predicted.vector()[i]),
                3.0 * m.measurement.sigma_rad[i] + (i == 2 ? 1e-4 : 1e-3))
          << "component " << i;
    }
    EXPECT_LT(m.epipolar_error_px, opts.max_epipolar_error_px);
  }
  EXPECT_EQ(measured, 3);
}

TEST_F(Fixture, MatchingHoldsInsideTheViewpointLimitsAndFailsOutside) {
  const StereoFrame f = camera.expose({0.0, 0.0, 0.03, 0.03}, 0.0);
  const AcquireResult r = acquire(f);
  ASSERT_TRUE(r.ok());
  const Eigen::Vector3d truth = true_point(f.joints, r.feature.first_left_px, {});
  const Eigen::Vector3d centre0 = head_centre(head.geometry);
  const Eigen::Vector3d view0 = truth - centre0;  // robot frame = world frame at the start
  // Inside: length ratios 1.35 and 0.75, angles of +-29 degrees (at +40 degrees this texture
  // already failed once: NSSD of a fixed patch degrades before the paper's 45 degree limit).
  // Outside: ratios 2.5 and 0.4, an angle of 63 degrees; the predicate rejects them and the
  // NSSD search fails there too.
  // Viewpoints: the robot backs off or approaches along the line of sight (length ratio), or
  // moves around the feature on a circle (angle), always fixating it.
  const auto measure_from = [&](double ratio, double angle_rad) {
    const Eigen::Vector3d flat{view0.x(), 0.0, view0.z()};
    const double range = flat.norm() * ratio;
    const double bearing0 = std::atan2(view0.x(), view0.z());
    const double bearing = bearing0 + angle_rad;
    // Head centre position on the ground (x, z) so that the feature is `range` away along
    // `bearing` (robot facing it).
    const double hx = truth.x() - range * std::sin(bearing);
    const double hz = truth.z() - range * std::cos(bearing);
    const world::GroundPose pose{hx, hz, bearing};
    camera.set_robot(pose);
    const Eigen::Vector3d p = pose.transform().inverse() * truth;
    const common::HeadAngles q = fixate(head.geometry, p);
    const StereoFrame g = camera.expose(q, 0.0);
    const IdealAngles predicted = ideal_angles(p - head_centre(head.geometry), 0.18);
    const auto e = project_innovation(head, g.joints, predicted,
                                      Eigen::Vector3d(1e-5, 1e-5, 1e-7).asDiagonal());
    const Eigen::Vector3d view_now = truth - pose.transform() * head_centre(head.geometry);
    const ViewpointCheck vc = check_viewpoint(view0, view_now);
    const FeatureMeasurement fm = measure_feature(head, g, r.feature.patch, *e, opts);
    const bool matched = e && fm.ok();
    return std::make_pair(vc.ok(), matched);
  };
  for (const auto& [ratio, angle] :
       {std::pair{1.0, 0.0}, std::pair{1.35, 0.0}, std::pair{0.75, 0.0}, std::pair{1.0, 0.5},
        std::pair{1.0, -0.5}}) {
    const auto [inside, matched] = measure_from(ratio, angle);
    EXPECT_TRUE(inside) << ratio << " " << angle;
    EXPECT_TRUE(matched) << "ratio " << ratio << " angle " << angle;
  }
  for (const auto& [ratio, angle] :
       {std::pair{2.5, 0.0}, std::pair{0.4, 0.0}, std::pair{1.0, 1.1}}) {
    const auto [inside, matched] = measure_from(ratio, angle);
    EXPECT_FALSE(inside) << ratio << " " << angle;
    EXPECT_FALSE(matched) << "ratio " << ratio << " angle " << angle;
  }
}

TEST_F(Fixture, ASearchRegionWithoutTheFeatureIsAFailure) {
  const StereoFrame f = camera.expose({0.0, 0.0, 0.03, 0.03}, 0.0);
  const AcquireResult r = acquire(f);
  ASSERT_TRUE(r.ok());
  const StereoFrame g = camera.expose(r.feature.fixation, 0.0);
  int failures = 0;
  for (const Eigen::Vector2d& off : {Eigen::Vector2d{80, 0}, Eigen::Vector2d{0, 90},
                                     Eigen::Vector2d{-120, 40}, Eigen::Vector2d{150, -100}}) {
    StereoEllipses e;
    e.left = {Eigen::Vector2d(head.left.cx_px, head.left.cy_px) + off,
              36.0 * Eigen::Matrix2d::Identity()};
    e.right = {Eigen::Vector2d(head.right.cx_px, head.right.cy_px) + off,
               36.0 * Eigen::Matrix2d::Identity()};
    const FeatureMeasurement m = measure_feature(head, g, r.feature.patch, e, opts);
    if (!m.ok()) ++failures;
    EXPECT_FALSE(m.ok()) << "false match at offset " << off.transpose();
  }
  EXPECT_EQ(failures, 4);
}

TEST_F(Fixture, StereoInconsistentMatchesAreRejected) {
  const StereoFrame f = camera.expose({0.0, 0.0, 0.03, 0.03}, 0.0);
  const AcquireResult r = acquire(f);
  ASSERT_TRUE(r.ok());
  StereoFrame g = camera.expose(r.feature.fixation, 0.0);
  // The right image shifted down by 6 px: the patch is found, but off the epipolar line.
  cv::Mat shifted(g.right.size(), g.right.type(), cv::Scalar(0));
  g.right(cv::Rect(0, 0, 640, 474)).copyTo(shifted(cv::Rect(0, 6, 640, 474)));
  g.right = shifted;
  StereoEllipses e;
  e.left = {{head.left.cx_px, head.left.cy_px}, 25.0 * Eigen::Matrix2d::Identity()};
  e.right = {{head.right.cx_px, head.right.cy_px + 6.0}, 25.0 * Eigen::Matrix2d::Identity()};
  const FeatureMeasurement m = measure_feature(head, g, r.feature.patch, e, opts);
  EXPECT_EQ(m.failure, MeasureFailure::stereo_inconsistent) << to_string(m.failure);
  EXPECT_NEAR(m.epipolar_error_px, 6.0, 1.5);
}

TEST_F(Fixture, TheHostKinematicsAgreeWithTheWorldsHead) {
  // Two independent implementations of the same chain (host belief, world truth) on one file.
  for (const common::HeadAngles& q :
       {common::HeadAngles{0.3, -0.2, 0.05, 0.1}, common::HeadAngles{-1.0, 0.4, 0.0, 0.2}}) {
    const CameraPoses p = camera_poses(head.geometry, q);
    const world::RigJoints rq{q.pan_rad, q.elevation_rad, q.vergence_left_rad,
                              q.vergence_right_rad};
    EXPECT_TRUE(p.left.isApprox(rig.left_in_robot(rq), 1e-12));
    EXPECT_TRUE(p.right.isApprox(rig.right_in_robot(rq), 1e-12));
  }
}

TEST_F(Fixture, AFlatSceneGivesNoCandidate) {
  const world::Scene flat = world::parse_scene(
      "textures:\n  g: {type: uniform, mean: 128}\nplanes:\n  - {texture: g, origin: [5, -5, 3],"
      " u: [-10, 0, 0], v: [0, 10, 0]}\n",
      "flat.yaml");
  world::RenderOptions o;
  o.noise_sigma = 2.0;
  world::Renderer rr(flat, o);
  testing::SimCameraSource cam(rr, rig, {}, [](double) { return common::HeadAngles{}; });
  const StereoFrame f = *cam.next();
  const AcquireResult r =
      acquire_feature(head, f, central_region({640, 480}),
                      [&](const common::HeadAngles& q) { return cam.expose(q, 0); });
  EXPECT_EQ(r.failure, AcquireFailure::no_candidate);
}

}  // namespace
}  // namespace vergence::vision
