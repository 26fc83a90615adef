// The simulated robot of `vergence run`: vergence-hil's emulator (the firmware core servoing the
// plant) in lockstep with the host, talking headlink through the real stream framing (COBS +
// CRC-32 over an in-process byte pipe, exactly what a pty would carry), and the world renderer
// as the stereo cameras, exposed at the trigger edge whose head angles the firmware latches.
//
// Everything runs on the caller's thread in simulated time: wait_until() steps the emulator
// servo tick by servo tick, pumps the link, sends the heartbeat every 25 ms of simulated time
// and takes the telemetry, so a run is deterministic for a seed and as fast as the CPU allows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "headlink/messages.hpp"
#include "vergence/robot/robot_port.hpp"
#include "vergence/world/scene.hpp"

namespace vergence::transport {
class MessageChannel;
}  // namespace vergence::transport

namespace vergence::sim {

class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimRobotOptions {
  std::filesystem::path robot_file;          // config/robot/*.yaml (plant)
  std::filesystem::path head_geometry_file;  // the head rig's truth (OpenCV YAML)
  std::filesystem::path world_file;          // config/worlds/*.yaml
  std::uint64_t seed = 1;
  double render_noise_sigma = 2.0;
  bool realtime = false;    // pace the steps to the wall clock (--realtime)
  double slip_scale = 1.0;  // multiplies the robot file's wheel slip noise (scenario slip_scale)
};

class SimRobot final : public robot::RobotPort {
 public:
  // Loads the files, boots the emulated head controller, handshakes, enables and homes it.
  // Throws SimError (or the loaders' errors) naming what failed.
  explicit SimRobot(const SimRobotOptions& options);
  ~SimRobot() override;

  double now_s() const override;
  void wait_until(double t_s) override;
  robot::HeadLimits head_limits() override;
  double saccade(const common::HeadAngles& target) override;
  common::HeadAngles head_angles() const override;
  double wheelbase_m() override;  // the robot file's (the emulated controller's odometry's)
  void drive(double steering_rad, double speed_mps) override;
  void stop() override;
  common::GroundPose odometry() const override;
  vision::StereoFrame capture() override;
  std::optional<common::GroundPose> true_pose() const override;
  std::optional<Eigen::Vector3d> true_point_at_left(const Eigen::Vector2d& px) const override;
  std::optional<cv::Mat> surveyed_left_image(const common::GroundPose& from,
                                             const common::HeadAngles& q) override;
  std::string describe() const override;

  // Writes head planner limits (all four head axes) into the node's parameters.
  void set_head_limits(double max_velocity_rad_s, double max_accel_rad_s2);

  // The host side of the lockstep headlink link to the emulated head controller (a frame tap
  // records it: robot::HeadlinkFrameTap), and the node's Hello of the handshake.
  transport::MessageChannel& channel();
  headlink::Hello node_hello() const;

  const world::Scene& scene() const;
  // Messages lost on the link (by sequence number) and refused commands, for the summary.
  std::uint64_t telemetry_lost() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::sim
