#include "vergence/world/renderer.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vergence::world {
namespace {

const std::string kHead = std::string(VERGENCE_SOURCE_DIR) + "/config/robot/head-geometry.yaml";

// A white 0.4 m square centred at (cx, cy, z) facing the camera on a black background.
Scene square_scene(double cx, double cy, double z) {
  return parse_scene(
      "background: 0\ntextures:\n  white: {type: uniform, mean: 250}\n"
      "planes:\n  - {texture: white, origin: [" +
          std::to_string(cx + 0.2) + ", " + std::to_string(cy - 0.2) + ", " + std::to_string(z) +
          "], u: [-0.4, 0, 0], v: [0, 0.4, 0]}\n",
      "square.yaml");
}

// Camera at the origin looking along +z of W, image x to W's -x (right), y down.
Eigen::Isometry3d camera_at_origin() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  return T;
}

cv::Point2d centroid(const cv::Mat& img) {
  const cv::Moments m = cv::moments(img, false);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(Renderer, ASquareAppearsWhereThePinholeModelPutsIt) {
  const Scene s = square_scene(0.3, -0.1, 4.0);
  RenderOptions o;
  o.noise_sigma = 0.0;
  Renderer r(s, o);
  Intrinsics in;
  const cv::Mat img = r.render(camera_at_origin(), in, 0.0);
  const cv::Point2d c = centroid(img);
  // Camera x = -W x, camera y = -W y.
  EXPECT_NEAR(c.x, in.cx_px + in.fx_px * (-0.3) / 4.0, 0.05);
  EXPECT_NEAR(c.y, in.cy_px + in.fy_px * (0.1) / 4.0, 0.05);
  // Area: 0.4 m at 4 m = 50 px square.
  EXPECT_NEAR(cv::countNonZero(img > 128), 2500, 2 * 50 * 1.5);
  EXPECT_NEAR(r.last_depth().at<float>(static_cast<int>(c.y), static_cast<int>(c.x)), 4.0f, 1e-4f);
  EXPECT_TRUE(std::isinf(r.last_depth().at<float>(0, 0)));
}

TEST(Renderer, RadialDistortionMovesOffCentreImagePoints) {
  const Scene s = square_scene(1.2, 0.9, 3.0);
  RenderOptions o;
  o.noise_sigma = 0.0;
  Renderer r(s, o);
  Intrinsics in;
  in.k1 = -0.2;
  const cv::Point2d c = centroid(r.render(camera_at_origin(), in, 0.0));
  const double x = -1.2 / 3.0;
  const double y = -0.9 / 3.0;
  const double f = 1.0 + in.k1 * (x * x + y * y);
  // Barrel distortion pulls the square towards the centre; the centroid of the distorted
  // square is close to (not exactly at) the distorted centre.
  EXPECT_NEAR(c.x, in.cx_px + in.fx_px * x * f, 1.5);
  EXPECT_NEAR(c.y, in.cy_px + in.fy_px * y * f, 1.5);
  EXPECT_GT(c.x, in.cx_px + in.fx_px * x + 5.0);
}

TEST(Renderer, PhotometricNoiseHasTheRequestedSd) {
  const Scene s = parse_scene(
      "textures:\n  grey: {type: uniform, mean: 120}\nplanes:\n"
      "  - {texture: grey, origin: [10, -10, 2], u: [-20, 0, 0],"
      " v: [0, 20, 0]}\n",
      "flat.yaml");
  RenderOptions o;
  o.noise_sigma = 3.0;
  Renderer r(s, o);
  const cv::Mat img = r.render(camera_at_origin(), Intrinsics{}, 0.0);
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_NEAR(mean[0], 120.0, 0.2);
  EXPECT_NEAR(sd[0], 3.0, 0.1);
  // And two exposures differ (fresh noise), while the scene without noise is exact.
  EXPECT_GT(cv::norm(img, r.render(camera_at_origin(), Intrinsics{}, 0.0), cv::NORM_L1), 0.0);
}

TEST(Renderer, NearerSurfacesHideFartherOnes) {
  const Scene s = parse_scene(
      "background: 0\ntextures:\n  a: {type: uniform, mean: 200}\n  b: {type: uniform, mean: 50}\n"
      "planes:\n  - {texture: b, origin: [0.2, -0.2, 2], u: [-0.4, 0, 0], v: [0, 0.4, 0]}\n"
      "  - {texture: a, origin: [1, -1, 5], u: [-2, 0, 0], v: [0, 2, 0]}\n",
      "occlusion.yaml");
  RenderOptions o;
  o.noise_sigma = 0.0;
  Renderer r(s, o);
  const cv::Mat img = r.render(camera_at_origin(), Intrinsics{}, 0.0);
  EXPECT_EQ(img.at<std::uint8_t>(240, 320), 50);
  EXPECT_EQ(img.at<std::uint8_t>(240, 320 + 80), 200);
}

TEST(Renderer, MoversAreDrawnAtTheExposureTime) {
  const Scene s = parse_scene(
      "background: 0\ntextures:\n  w: {type: uniform, mean: 240}\nmovers:\n"
      "  - {size: [0.5, 3, 0.5], texture: w, trajectory: [{t_s: 0, x_m: -3, z_m: 5},"
      " {t_s: 10, x_m: 3, z_m: 5}]}\n",
      "mover.yaml");
  RenderOptions o;
  o.noise_sigma = 0.0;
  Renderer r(s, o);
  Eigen::Isometry3d cam = camera_at_origin();
  cam.translation() = Eigen::Vector3d(0, 1.0, 0);
  EXPECT_LT(centroid(r.render(cam, Intrinsics{}, 5.0)).x, 320.5 + 2.0);
  EXPECT_GT(centroid(r.render(cam, Intrinsics{}, 5.0)).x, 319.5 - 2.0);
  // At t = 8 it is at x = +1.8 (left), so to the image's left.
  EXPECT_LT(centroid(r.render(cam, Intrinsics{}, 8.0)).x, 200.0);
}

TEST(Rig, CamerasFollowTheKinematicChain) {
  const HeadRig rig = load_head_rig(kHead);
  const RigJoints q{0.3, 0.1, 0.05, 0.05};
  const Eigen::Isometry3d l = rig.left_in_robot(q);
  const Eigen::Isometry3d rr = rig.right_in_robot(q);
  EXPECT_NEAR((l.translation() - rr.translation()).norm(), rig.interocular_m, 0.01);
  // Pan to the left: the optical axes point to +x.
  EXPECT_GT(l.linear().col(2).x(), 0.2);
  // Robot pose transform: heading pi/2 faces +x.
  const GroundPose p{1.0, 2.0, M_PI / 2};
  const Eigen::Vector3d fwd = p.transform().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(fwd.x(), 1.0, 1e-12);
  EXPECT_NEAR((p.transform() * Eigen::Vector3d::Zero() - Eigen::Vector3d(1, 0, 2)).norm(), 0,
              1e-12);
}

}  // namespace
}  // namespace vergence::world
