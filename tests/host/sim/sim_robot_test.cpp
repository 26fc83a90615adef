// SimRobot's survey of a known landmark's appearance (RobotPort::surveyed_left_image): the left
// image the cameras would see from a given robot pose and head angles.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vergence/sim/sim_robot.hpp"

namespace vergence::sim {
namespace {

SimRobotOptions corridor_robot() {
  SimRobotOptions o;
  const std::filesystem::path config{VERGENCE_CONFIG_DIR};
  o.robot_file = config / "robot/default.yaml";
  o.head_geometry_file = config / "robot/head-geometry.yaml";
  o.world_file = config / "worlds/corridor.yaml";
  o.render_noise_sigma = 0.0;
  return o;
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_L1) / static_cast<double>(a.total());
}

TEST(SimRobotSurvey, FromTheTruePoseItIsTheCameraFrameAndFromElsewhereItIsNot) {
  SimRobot robot{corridor_robot()};
  const vision::StereoFrame f = robot.capture();
  const auto truth = robot.true_pose();
  ASSERT_TRUE(truth);
  const auto same = robot.surveyed_left_image(*truth, f.joints);
  ASSERT_TRUE(same);
  ASSERT_EQ(same->size(), f.left.size());
  ASSERT_EQ(same->type(), f.left.type());
  // The latched encoder angles are the true ones to the encoder's resolution.
  EXPECT_LT(mean_abs_difference(*same, f.left), 1.0);
  common::GroundPose aside = *truth;
  aside.x_m += 0.05;
  aside.phi_rad += 0.02;
  const auto other = robot.surveyed_left_image(aside, f.joints);
  ASSERT_TRUE(other);
  EXPECT_GT(mean_abs_difference(*other, f.left), 5.0 * mean_abs_difference(*same, f.left) + 1.0);
}

}  // namespace
}  // namespace vergence::sim
