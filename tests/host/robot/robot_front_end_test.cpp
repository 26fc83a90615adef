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

}  // namespace
}  // namespace vergence::robot
