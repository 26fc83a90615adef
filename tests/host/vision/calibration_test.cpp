#include "vergence/vision/calibration.hpp"

#include "vergence/vision/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace vergence::vision {
namespace {

using ::testing::HasSubstr;

// OpenCV's stereo sample images: a 9x6 (inner corners) chessboard seen by a stereo pair, shipped
// by Debian's opencv-doc package (scripts/setup installs it).
const std::string kSamples = "/usr/share/doc/opencv-doc/examples/data/";

// Reference: OpenCV 4.6.0's own sample, samples/cpp/stereo_calib.cpp (from opencv-doc, built
// unchanged and run as `stereo_calib -w=9 -h=6 -s=1 -nr stereo_calib.xml` on these images),
// prints "13 pairs have been successfully detected", "done with RMS error=0.634183" and
// "average epipolar err = 0.445411". The sample fixes k3..k5, zero tangential distortion and
// one focal length with the rational model. With those constraints (CalibrationModel::
// kOpenCvSample) we must reproduce its numbers within 0.02 px (corner detection differs only in
// the sample's retry at 2x scale). Our default model (each camera alone with its own focal
// lengths and tangential terms, then a joint refinement) has more freedom, so its RMS must be
// no worse than the sample's and its epipolar error no worse either.
constexpr double kReferenceRmsPx = 0.634183;
constexpr double kReferenceEpipolarPx = 0.445411;

std::vector<std::string> sample_list(const std::string& side) {
  std::vector<std::string> out;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof name, "%s%02d.jpg", side.c_str(), i);
    out.push_back(kSamples + name);
  }
  return out;
}

TEST(Calibration, MatchesOpenCVsStereoSampleOnItsImages) {
  ASSERT_TRUE(std::filesystem::exists(kSamples + "left01.jpg"))
      << "install opencv-doc (scripts/setup)";
  const auto sample = calibrate_stereo(sample_list("left"), sample_list("right"), {9, 6, 0.025}, 3,
                                       CalibrationModel::opencv_sample);
  EXPECT_EQ(sample.used_left.size(), 13u);
  EXPECT_NEAR(sample.model.rms_px, kReferenceRmsPx, 0.02);
  EXPECT_NEAR(sample.mean_epipolar_error_px, kReferenceEpipolarPx, 0.02);
  const auto r = calibrate_stereo(sample_list("left"), sample_list("right"), {9, 6, 0.025});
  EXPECT_EQ(r.used_left.size(), 13u);
  EXPECT_LE(r.model.rms_px, kReferenceRmsPx + 0.01);
  EXPECT_GT(r.model.rms_px, 0.1);
  EXPECT_LE(r.mean_epipolar_error_px, kReferenceEpipolarPx + 0.01);
  // A horizontal pair: the right camera sits along the left camera's +x axis, so T = -R c
  // points along -x.
  const cv::Vec3d T = r.model.T;
  EXPECT_LT(T[0], 0.0);
  EXPECT_GT(std::abs(T[0]), 0.9 * cv::norm(T));
  EXPECT_EQ(r.model.left.width_px, 640);
  EXPECT_EQ(r.model.left.height_px, 480);
}

TEST(Calibration, GlobsAndBoards) {
  const auto left = expand_glob(kSamples + "left0*.jpg");
  EXPECT_EQ(left.size(), 9u);
  EXPECT_TRUE(std::is_sorted(left.begin(), left.end()));
  EXPECT_THROW(expand_glob("/nonexistent/*.jpg"), VisionError);
  const ChessboardSpec b = parse_board("9x6", 0.025);
  EXPECT_EQ(b.inner_cols, 9);
  EXPECT_EQ(b.inner_rows, 6);
  EXPECT_THROW(parse_board("9by6", 0.025), VisionError);
  EXPECT_THROW(parse_board("1x6", 0.025), VisionError);
  EXPECT_THROW(parse_board("9x6", -1.0), VisionError);
}

TEST(Calibration, BadInputIsAClearError) {
  const std::string tmp = (std::filesystem::temp_directory_path() / "vergence_not_an_image.jpg");
  {
    std::ofstream f(tmp);
    f << "this is not a JPEG";
  }
  try {
    calibrate_stereo({kSamples + "left01.jpg"}, {"/nonexistent/right01.jpg"}, {9, 6, 0.025}, 1);
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/right01.jpg"));
    EXPECT_THAT(e.what(), HasSubstr("no such image"));
  }
  try {
    calibrate_stereo({tmp}, {kSamples + "right01.jpg"}, {9, 6, 0.025}, 1);
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot read as an image"));
  }
  try {
    // Images without a chessboard.
    calibrate_stereo({kSamples + "aloeL.jpg"}, {kSamples + "aloeR.jpg"}, {9, 6, 0.025}, 1);
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("board was found in both images of 0 pairs"));
  }
  try {
    calibrate_stereo(sample_list("left"), {kSamples + "right01.jpg"}, {9, 6, 0.025});
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("must pair up"));
  }
  try {
    calibrate_stereo({kSamples + "left01.jpg"}, {kSamples + "aloeR.jpg"}, {9, 6, 0.025}, 1);
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("image size"));
  }
  std::filesystem::remove(tmp);
}

}  // namespace
}  // namespace vergence::vision
