#include "vergence/vision/video_source.hpp"

#include "vergence/vision/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vergence::vision {
namespace {

using ::testing::HasSubstr;

const std::string kSamples = "/usr/share/doc/opencv-doc/examples/data/";

TEST(VideoCaptureSource, ReadsAnImageSequenceAsGrayStereoFrames) {
  // left01..left09 / right01..right09 through VideoCapture's image-sequence backend.
  int stamped = 0;
  VideoCaptureSource src(kSamples + "left%02d.jpg", kSamples + "right%02d.jpg",
                         [&](StereoFrame& f) {
                           f.time_s = 0.1 * stamped++;
                           f.joints_latched = true;
                         });
  int frames = 0;
  while (auto f = src.next()) {
    EXPECT_EQ(f->left.type(), CV_8UC1);
    EXPECT_EQ(f->right.type(), CV_8UC1);
    EXPECT_EQ(f->left.cols, 640);
    EXPECT_TRUE(f->joints_latched);
    ++frames;
    ASSERT_LT(frames, 100);
  }
  EXPECT_EQ(frames, 9);  // left10 does not exist: the sequence ends after 09
  EXPECT_EQ(stamped, 9);
}

TEST(VideoCaptureSource, AMissingSourceIsNamed) {
  try {
    VideoCaptureSource src("/nonexistent/left%02d.jpg", kSamples + "right%02d.jpg");
    FAIL();
  } catch (const VisionError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/left%02d.jpg"));
  }
}

}  // namespace
}  // namespace vergence::vision
