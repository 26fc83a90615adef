// RobotFrontEnd's messages of a frame: a camera's calibration as sensor_msgs/CameraInfo and an
// image as sensor_msgs/Image.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <stdexcept>

#include "vergence/robot/robot_front_end.hpp"

namespace vergence::robot {
namespace {

TEST(CameraMessages, ARationalModelKeepsItsEightCoefficients) {
  vision::CameraModel c;
  c.distortion = {0.1, -0.2, 0.001, 0.002, 0.05, 0.3, 0.0, 0.0};
  const topics::CameraInfo m = camera_info(c);
  EXPECT_EQ(m.distortion_model, "rational_polynomial");
  ASSERT_EQ(m.d.size(), 8U);
  EXPECT_EQ(m.d[5], 0.3);
  EXPECT_EQ(m.p[3], 0.0) << "a single camera: no baseline term";
  c.distortion[5] = 0.0;
  EXPECT_EQ(camera_info(c).d.size(), 5U);
  EXPECT_THROW(image_message(cv::Mat(4, 4, CV_16UC1)), std::invalid_argument);
  const topics::Image colour = image_message(cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_EQ(colour.encoding, "bgr8");
  EXPECT_EQ(colour.step, 18U);
  EXPECT_EQ(colour.data.data[2], 3);
}

TEST(RobotFrontEnd, AnImageMessageIsTheMatBack) {
  cv::Mat grey(3, 5, CV_8UC1);
  for (int i = 0; i < grey.rows * grey.cols; ++i)
    grey.data[i] = static_cast<std::uint8_t>(i);
  for (const cv::Mat& m : {grey, cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3))}) {
    const cv::Mat back = image_mat(image_message(m));
    ASSERT_EQ(back.type(), m.type());
    ASSERT_EQ(back.size(), m.size());
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
  }
  topics::Image short_data = image_message(grey);
  short_data.height = 4;  // more rows than the bytes hold
  EXPECT_THROW((void)image_mat(short_data), std::invalid_argument);
  topics::Image other = image_message(grey);
  other.encoding = "rgb16";
  EXPECT_THROW((void)image_mat(other), std::invalid_argument);
}

}  // namespace
}  // namespace vergence::robot
