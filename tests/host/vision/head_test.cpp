#include "vergence/vision/head.hpp"

#include "vergence/vision/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <random>

namespace vergence::vision {
namespace {

using ::testing::HasSubstr;

const std::string kHeadFile = std::string(VERGENCE_SOURCE_DIR) + "/config/robot/head-geometry.yaml";

HeadModel ideal_head() {
  HeadModel h;  // zero offsets, no distortion
  return h;
}

TEST(Head, IdealAnglesRoundTrip) {
  const Eigen::Vector3d h{0.7, -0.3, 2.5};
  const IdealAngles a = ideal_angles(h, 0.18);
  EXPECT_GT(a.pan_rad, 0.0);  // to the left is positive
  EXPECT_LT(a.elevation_rad, 0.0);
  EXPECT_NEAR(a.vergence_rad, std::atan(0.09 / h.norm()), 1e-15);
  EXPECT_NEAR((ideal_point(a, 0.18) - h).norm(), 0.0, 1e-12);
}

TEST(Head, ForwardKinematicsOfTheIdealHeadAtZero) {
  const HeadModel h = ideal_head();
  const CameraPoses p = camera_poses(h.geometry, {});
  EXPECT_NEAR((p.left.translation() - Eigen::Vector3d(0.09, 1.305, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.right.translation() - Eigen::Vector3d(-0.09, 1.305, 0.0)).norm(), 0.0, 1e-15);
  // Camera z is forward, camera x is to the right (robot -x), camera y is down.
  EXPECT_NEAR((p.left.linear().col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.left.linear().col(0) + Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.left.linear().col(1) + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
}

TEST(Head, JointSignsFollowTheInterfaces) {
  const HeadModel h = ideal_head();
  // Positive pan turns the optical axes towards +x (left), positive elevation up, positive
  // vergence turns each eye inwards.
  const auto axis = [&](const common::HeadAngles& q, bool left) {
    const CameraPoses p = camera_poses(h.geometry, q);
    return Eigen::Vector3d((left ? p.left : p.right).linear().col(2));
  };
  EXPECT_GT(axis({0.2, 0, 0, 0}, true).x(), 0.1);
  EXPECT_GT(axis({0, 0.2, 0, 0}, true).y(), 0.1);
  EXPECT_LT(axis({0, 0, 0.2, 0}, true).x(), -0.1);
  EXPECT_GT(axis({0, 0, 0, 0.2}, false).x(), 0.1);
}

TEST(Head, FixationOfTheIdealHeadIsTheIdealAngles) {
  const HeadModel h = ideal_head();
  const Eigen::Vector3d p{0.8, 1.7, 3.0};
  const common::HeadAngles q = fixate(h.geometry, p);
  const IdealAngles a = ideal_angles(p - head_centre(h.geometry), h.geometry.interocular_m);
  EXPECT_NEAR(q.pan_rad, a.pan_rad, 1e-9);
  EXPECT_NEAR(q.elevation_rad, a.elevation_rad, 1e-9);
  EXPECT_NEAR(q.vergence_left_rad, a.vergence_rad, 1e-9);
  EXPECT_NEAR(q.vergence_right_rad, a.vergence_rad, 1e-9);
}

TEST(Head, FixationWithOffsetsCentresThePointInBothImages) {
  const HeadModel h = load_head_model(kHeadFile);
  ASSERT_GT(h.geometry.vergence_offset_m.norm(), 0.0) << "the default head should have offsets";
  for (const Eigen::Vector3d& p : {Eigen::Vector3d{0.8, 1.7, 3.0}, Eigen::Vector3d{-1.5, 0.4, 2.0},
                                   Eigen::Vector3d{0.0, 1.3, 8.0}}) {
    const common::HeadAngles q = fixate(h.geometry, p);
    const StereoProjection s = project(h, q, p);
    ASSERT_TRUE(s.left && s.right);
    EXPECT_NEAR((*s.left - Eigen::Vector2d(h.left.cx_px, h.left.cy_px)).norm(), 0.0, 1e-6);
    EXPECT_NEAR((*s.right - Eigen::Vector2d(h.right.cx_px, h.right.cy_px)).norm(), 0.0, 1e-6);
  }
}

TEST(Head, TriangulationInvertsProjection) {
  const HeadModel h = load_head_model(kHeadFile);
  const Eigen::Vector3d p{0.4, 1.1, 2.2};
  const common::HeadAngles q{0.1, -0.05, 0.03, 0.05};
  const StereoProjection s = project(h, q, p);
  ASSERT_TRUE(s.left && s.right);
  const auto back = triangulate(h, q, *s.left, *s.right);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR((*back - p).norm(), 0.0, 1e-7);
}

TEST(Head, MeasurementNoiseMatchesMonteCarlo) {
  // First-order propagated SDs of (alpha, e, gamma) against 2000 noisy re-measurements.
  const HeadModel h = load_head_model(kHeadFile);
  const Eigen::Vector3d p{0.5, 1.5, 3.0};
  const common::HeadAngles q = fixate(h.geometry, p);
  const StereoProjection s = project(h, q, p);
  MeasurementNoiseOptions noise;
  noise.image_sigma_px = 0.5;
  noise.joint_sigma_rad = 0.0;
  noise.min_sigma_rad = 0.0;
  const auto m = measure_ideal(h, q, *s.left, *s.right, noise);
  ASSERT_TRUE(m.has_value());
  const IdealAngles truth = ideal_angles(p - head_centre(h.geometry), h.geometry.interocular_m);
  EXPECT_NEAR((m->angles.vector() - truth.vector()).norm(), 0.0, 1e-9);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.5);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  const int trials = 2000;
  for (int i = 0; i < trials; ++i) {
    const Eigen::Vector2d l = *s.left + Eigen::Vector2d(n(rng), n(rng));
    const Eigen::Vector2d r = *s.right + Eigen::Vector2d(n(rng), n(rng));
    const auto p2 = triangulate(h, q, l, r);
    ASSERT_TRUE(p2.has_value());
    const Eigen::Vector3d d =
        ideal_angles(*p2 - head_centre(h.geometry), h.geometry.interocular_m).vector() -
        truth.vector();
    sum += d;
    sum2 += d.cwiseProduct(d);
  }
  for (int i = 0; i < 3; ++i) {
    const double sd = std::sqrt(sum2[i] / trials - std::pow(sum[i] / trials, 2));
    EXPECT_NEAR(sd / m->sigma_rad[i], 1.0, 0.1) << "component " << i;
  }
}

TEST(Head, InnovationEllipsesCoverTheirSamples) {
  const HeadModel h = load_head_model(kHeadFile);
  const Eigen::Vector3d p{0.5, 1.5, 3.0};
  const common::HeadAngles q = fixate(h.geometry, p);
  const IdealAngles a = ideal_angles(p - head_centre(h.geometry), h.geometry.interocular_m);
  Eigen::Matrix3d S = Eigen::Vector3d(4e-4, 2e-4, 1e-6).asDiagonal();
  S(0, 1) = S(1, 0) = 1e-4;
  const auto e = project_innovation(h, q, a, S);
  ASSERT_TRUE(e.has_value());
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  const Eigen::Matrix3d L = llt.matrixL();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  int inside = 0;
  const int trials = 2000;
  const Eigen::Matrix2d Cinv = e->left.covariance_px2.inverse();
  for (int i = 0; i < trials; ++i) {
    const Eigen::Vector3d d = L * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const IdealAngles s{a.pan_rad + d[0], a.elevation_rad + d[1], a.vergence_rad + d[2]};
    const auto px = project(h, q, head_centre(h.geometry) + ideal_point(s, 0.18)).left;
    ASSERT_TRUE(px.has_value());
    const Eigen::Vector2d r = *px - e->left.centre_px;
    if (r.dot(Cinv * r) <= 9.0) ++inside;
  }
  // chi-square with 2 dof: P(<= 9) = 0.989.
  EXPECT_GT(inside, static_cast<int>(0.97 * trials));
  EXPECT_LT(inside, trials);
}

TEST(Head, ViewpointLimitsAreThePapers) {
  const Eigen::Vector3d v0{0.0, 0.0, 2.0};
  EXPECT_TRUE(check_viewpoint(v0, {0.0, 0.0, 2.7}).ok());
  EXPECT_FALSE(check_viewpoint(v0, {0.0, 0.0, 2.9}).length_ok);
  EXPECT_TRUE(check_viewpoint(v0, {0.0, 0.0, 1.45}).ok());
  EXPECT_FALSE(check_viewpoint(v0, {0.0, 0.0, 1.4}).length_ok);
  const auto at = [](double deg) {
    const double r = deg * M_PI / 180.0;
    return Eigen::Vector3d{2.0 * std::sin(r), 0.0, 2.0 * std::cos(r)};
  };
  EXPECT_TRUE(check_viewpoint(v0, at(44.0)).ok());
  EXPECT_FALSE(check_viewpoint(v0, at(46.0)).angle_ok);
}

TEST(Head, ParseErrorsNameTheKey) {
  try {
    parse_head_model("%YAML:1.0\n---\nhead_height_m: 1.3\n", "head.yaml");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("head.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("interocular_m"));
  }
  try {
    parse_head_model(
        "%YAML:1.0\n---\ninterocular_m: 0.2\nhead_height_m: 1.3\n"
        "vergence_offset_m: [0, 1]\n",
        "head.yaml");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("vergence_offset_m"));
    EXPECT_THAT(e.what(), HasSubstr("3 numbers"));
  }
  try {
    parse_head_model(
        "%YAML:1.0\n---\ninterocular_m: 0.2\nhead_height_m: 1.3\n"
        "image_width: 640\nimage_height: 480\n",
        "head.yaml");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera_matrix_left"));
  }
  EXPECT_THROW(load_head_model("/nonexistent/head.yaml"), VisionError);
}

}  // namespace
}  // namespace vergence::vision
