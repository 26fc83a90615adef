#include "vergence/vision/camera.hpp"

#include "vergence/vision/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <filesystem>

namespace vergence::vision {
namespace {

using ::testing::HasSubstr;

CameraModel rational_camera() {
  CameraModel c;
  c.fx_px = 520.0;
  c.fy_px = 515.0;
  c.cx_px = 322.0;
  c.cy_px = 241.0;
  c.distortion = {-0.21, 0.05, 0.001, -0.0015, 0.01, 0.02, 0.001, 0.0};
  return c;
}

TEST(CameraModel, ProjectionAgreesWithOpenCV) {
  const CameraModel c = rational_camera();
  std::vector<cv::Point3d> pts{{0.1, -0.2, 1.5}, {-0.6, 0.4, 2.0}, {0.0, 0.0, 3.0}};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.camera_matrix(),
                    c.distortion_coeffs(), ref);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto px = c.project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR(px->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(px->y(), ref[i].y, 1e-9);
  }
  EXPECT_FALSE(c.project({0.0, 0.0, -1.0}).has_value());
}

TEST(CameraModel, UndistortInvertsDistort) {
  const CameraModel c = rational_camera();
  for (double x = -0.5; x <= 0.5; x += 0.25) {
    for (double y = -0.4; y <= 0.4; y += 0.2) {
      const Eigen::Vector2d px = c.distort_normalised({x, y});
      const Eigen::Vector2d back = c.undistort_pixel(px);
      EXPECT_NEAR(back.x(), x, 1e-7);
      EXPECT_NEAR(back.y(), y, 1e-7);
    }
  }
}

TEST(StereoModel, SaveLoadRoundTrip) {
  StereoModel m;
  m.left = rational_camera();
  m.right = rational_camera();
  m.right.fx_px = 530.0;
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), m.R);
  m.T = {-0.2, 0.001, 0.003};
  m.rms_px = 0.42;
  const std::string path =
      (std::filesystem::temp_directory_path() / "vergence_stereo_roundtrip.yaml").string();
  save_stereo_model(path, m);
  const StereoModel back = load_stereo_model(path);
  EXPECT_DOUBLE_EQ(back.right.fx_px, 530.0);
  EXPECT_DOUBLE_EQ(back.left.distortion[0], -0.21);
  EXPECT_DOUBLE_EQ(back.T[0], -0.2);
  EXPECT_NEAR(cv::norm(cv::Mat(back.R), cv::Mat(m.R)), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(back.rms_px, 0.42);
  std::filesystem::remove(path);
}

std::string matrix(const std::string& key, int rows, int cols) {
  std::string data;
  for (int i = 0; i < rows * cols; ++i)
    data += (i ? ", " : "") + std::string(i % 4 == 0 ? "1." : "0.");
  return key + ": !!opencv-matrix\n  rows: " + std::to_string(rows) +
         "\n  cols: " + std::to_string(cols) + "\n  dt: d\n  data: [ " + data + " ]\n";
}

std::string stereo_text(int kl_rows, int kl_cols, int dl_cols) {
  return "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n" +
         matrix("camera_matrix_left", kl_rows, kl_cols) + matrix("dist_coeffs_left", 1, dl_cols) +
         matrix("camera_matrix_right", 3, 3) + matrix("dist_coeffs_right", 1, 5) +
         matrix("R", 3, 3) + matrix("T", 3, 1);
}

TEST(StereoModel, ParsesAWellFormedFile) {
  const StereoModel m = parse_stereo_model(stereo_text(3, 3, 5), "good.yaml");
  EXPECT_EQ(m.left.width_px, 640);
  EXPECT_DOUBLE_EQ(m.left.fx_px, 1.0);
}

TEST(StereoModel, WrongSizesAreNamed) {
  try {
    parse_stereo_model(stereo_text(3, 2, 5), "calib.yaml");
    FAIL() << "a 3x2 camera matrix was accepted";
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("calib.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("camera_matrix_left"));
    EXPECT_THAT(e.what(), HasSubstr("3x2"));
    EXPECT_THAT(e.what(), HasSubstr("expected 3x3"));
  }
  try {
    parse_stereo_model(stereo_text(3, 3, 7), "calib.yaml");
    FAIL() << "7 distortion coefficients were accepted";
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dist_coeffs_left"));
  }
}

TEST(StereoModel, OtherBadInputIsNamed) {
  EXPECT_THROW(parse_stereo_model("not: [valid", "x.yaml"), VisionError);
  EXPECT_THROW(parse_stereo_model("%YAML:1.0\n---\nimage_width: 640\n", "x.yaml"), VisionError);
  std::string not_rotation = stereo_text(3, 3, 5);
  not_rotation.replace(not_rotation.find("R: "), 1, "Q");  // R missing
  try {
    parse_stereo_model(not_rotation, "x.yaml");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing key 'R'"));
  }
  const std::string scaled = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n" +
                             matrix("camera_matrix_left", 3, 3) + matrix("dist_coeffs_left", 1, 5) +
                             matrix("camera_matrix_right", 3, 3) +
                             matrix("dist_coeffs_right", 1, 5) +
                             "R: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                             "  data: [2,0,0,0,2,0,0,0,2]\n" +
                             matrix("T", 3, 1);
  try {
    parse_stereo_model(scaled, "x.yaml");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not a rotation"));
  }
  EXPECT_THROW(load_stereo_model("/nonexistent/calib.yaml"), VisionError);
}

}  // namespace
}  // namespace vergence::vision
