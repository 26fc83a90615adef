// RobotFrontEnd's messages of a frame: a camera's calibration as sensor_msgs/CameraInfo and an
// image as sensor_msgs/Image.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "transform_isometry.hpp"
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

namespace vergence::robot {
namespace {

using testing::isometry;

// The head's links on /tf compose to the cameras of the host's head model: base_link (REP-103,
// x forward, y left, z up) down to each optical frame (z along the view, x right, y down).
TEST(HeadTransforms, TheChainComposesToTheModelsCameraPoses) {
  vision::HeadGeometry g;
  g.pan_axis_offset_m = {0.0, 0.01, 0.02};
  g.elevation_offset_m = {0.0, 0.05, 0.0};
  g.vergence_offset_m = {0.0, 0.02, 0.03};
  g.optical_centre_offset_m = {0.005, 0.0, 0.04};
  const common::HeadAngles q{0.3, -0.1, 0.05, 0.07};
  const auto tf = head_transforms(g, q, topics::Time{5, 0});
  ASSERT_EQ(tf.size(), 6U);
  std::map<std::string, Eigen::Isometry3d> in_base{{"base_link", Eigen::Isometry3d::Identity()}};
  for (const auto& t : tf) {
    ASSERT_TRUE(in_base.contains(t.header.frame_id)) << "parents come first";
    in_base[t.child_frame_id] = in_base[t.header.frame_id] * isometry(t.transform);
    EXPECT_EQ(t.header.stamp.sec, 5);
  }
  Eigen::Matrix3d base_in_robot;  // base_link's axes in the robot frame (x left, y up, z forward)
  base_in_robot << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const vision::CameraPoses cams = vision::camera_poses(g, q);
  for (const auto& [name, cam] : {std::pair{"left_camera_optical_frame", cams.left},
                                  std::pair{"right_camera_optical_frame", cams.right}}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(in_base.contains(name));
    const Eigen::Isometry3d& b = in_base.at(name);
    const Eigen::Vector3d origin = base_in_robot.transpose() * cam.translation();
    EXPECT_LT((b.translation() - origin).norm(), 1e-12);
    EXPECT_LT((b.linear() - base_in_robot.transpose() * cam.linear()).norm(), 1e-12);
  }
  // Looking straight ahead the optical z axis is base_link's x, and the left camera is left.
  const auto ahead = head_transforms(g, {0, 0, 0, 0}, topics::Time{});
  std::map<std::string, Eigen::Isometry3d> p{{"base_link", Eigen::Isometry3d::Identity()}};
  for (const auto& t : ahead)
    p[t.child_frame_id] = p[t.header.frame_id] * isometry(t.transform);
  const Eigen::Isometry3d& left = p.at("left_camera_optical_frame");
  EXPECT_NEAR(left.linear().col(2).x(), 1.0, 1e-12);
  EXPECT_NEAR(left.linear().col(1).z(), -1.0, 1e-12) << "image y down";
  EXPECT_GT(left.translation().y(), p.at("right_camera_optical_frame").translation().y());
  EXPECT_NEAR(left.translation().z(), g.head_height_m + 0.01 + 0.05 + 0.02, 1e-12);
}

}  // namespace
}  // namespace vergence::robot
