// The robot path's GPIO wiring against the emulated head controller (firmware core and plant)
// over a headlink session: while ClientRobotOptions::motion_allowed says no (the e-stop),
// ClientRobot commands no motion (drive and saccade throw EmergencyStop, which ends the run);
// the camera trigger fires before each frame.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "emulated_node.hpp"
#include "no_cameras.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/robot/client_robot.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::robot {
namespace {

using test::NoCameras;

// The emulated head controller behind a connected client, and no cameras.
class ClientRobotOnEmulator : public ::testing::Test {
 protected:
  ClientRobotOnEmulator() { client.connect(); }
  test::EmulatedNode node{plant::default_robot_config_path(VERGENCE_SOURCE_DIR)};
  std::unique_ptr<transport::MessageChannel> channel =
      transport::make_stream_channel(node.host_end());
  link::Client client{*channel};
  NoCameras cameras;
};

TEST_F(ClientRobotOnEmulator, NoMotionIsCommandedWhileTheEstopIsEngaged) {
  std::atomic<bool> allowed{true};
  ClientRobotOptions options;
  options.motion_allowed = [&] { return allowed.load(); };
  ClientRobot robot(client, cameras, options);
  const double pan0 = robot.head_angles().pan_rad;  // the firmware's frame (homed)
  const double truth0 = node.pan_rad();
  allowed = false;
  EXPECT_THROW(robot.drive(0.0, 0.2), EmergencyStop);
  EXPECT_THROW(robot.saccade(common::HeadAngles{0.2, 0.0, 0.05, 0.05}), EmergencyStop);
  robot.wait_until(robot.now_s() + 0.5);
  EXPECT_NEAR(node.pan_rad(), truth0, 0.002);  // the head did not move
  EXPECT_NEAR(robot.head_angles().pan_rad, pan0, 0.002);
  EXPECT_EQ(robot.stats().saccades_planned, 0u);
  EXPECT_NO_THROW(robot.stop());  // stopping is always allowed
  allowed = true;
  EXPECT_GT(robot.saccade(common::HeadAngles{0.2, 0.0, 0.05, 0.05}), 0.0);
  robot.wait_until(robot.now_s() + 0.6);
  EXPECT_NEAR(robot.head_angles().pan_rad, 0.2, 0.005);
  EXPECT_NEAR(node.pan_rad() - truth0, 0.2 - pan0, 0.005);
}

TEST_F(ClientRobotOnEmulator, TheCameraTriggerFiresBeforeEachFrame) {
  int pulses = 0;
  ClientRobotOptions options;
  options.trigger = [&] { ++pulses; };
  ClientRobot robot(client, cameras, options);
  EXPECT_THROW(robot.capture(), CamerasEnded);  // the trigger fired, then the source had none
  EXPECT_EQ(pulses, 1);
}

}  // namespace
}  // namespace vergence::robot
