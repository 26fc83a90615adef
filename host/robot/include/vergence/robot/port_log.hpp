// What a run learnt from its robot, as messages, and a robot made of them (recording and
// replay, issue 18).
//
// PortRecorder stands between the pipeline and its RobotPort: every call goes through to the
// robot, and the call with its answer (or the exception it threw) is published on /robot/port
// (topics::PortCall, the port's own doubles exactly), each capture's pixels on
// /camera/*/image_raw and its head angles on /joint_states. ReplayRobot is a RobotPort that
// answers from such a log: the same code with the same options makes the same calls in the same
// order and gets the same answers, so a replayed run is the recorded one, bit for bit. When a
// replay asks something else (an option changed what the pipeline does), the replay says once
// where it diverged and from then on answers from the recording by time: the frame captured
// at or after the present, the odometry and the truth last recorded before it, a saccade priced by
// the head's limits and arriving at once. The images stay what the recorded head looked at; that is
// the limit of replaying active vision.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "vergence/robot/robot_port.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::robot {

class PortRecorder final : public RobotPort {
 public:
  // Publishes onto `bus` what the sinks want of it; forwards everything to `robot`.
  PortRecorder(RobotPort& robot, topics::Bus& bus);

  double now_s() const override;
  void wait_until(double t_s) override;
  HeadLimits head_limits() override;
  double saccade(const common::HeadAngles& target) override;
  common::HeadAngles head_angles() const override;
  double wheelbase_m() override;
  void drive(double steering_rad, double speed_mps) override;
  void stop() override;
  common::GroundPose odometry() const override;
  vision::StereoFrame capture() override;
  std::optional<common::GroundPose> true_pose() const override;
  std::optional<Eigen::Vector3d> true_point_at_left(const Eigen::Vector2d& px) const override;
  std::optional<cv::Mat> surveyed_left_image(const common::GroundPose& from,
                                             const common::HeadAngles& q) override;
  std::string describe() const override;

 private:
  // Runs `call` on the robot; publishes what it was asked (args) and what it answered
  // (`answer` fills the result from the value) or threw, then returns or rethrows.
  template <class F, class A>
  auto record(std::uint8_t kind, std::vector<double> args, F&& call, A&& answer) const
      -> decltype(call());
  void publish(topics::PortCall&& m) const;

  RobotPort& robot_;
  topics::Bus& bus_;
  mutable std::uint64_t seq_ = 0;
  mutable double known_t_ = 0.0;  // the robot's time as the pipeline last learnt it
};

// The messages a ReplayRobot answers from, in the order they were published.
struct PortLog {
  std::vector<topics::PortCall> calls;
  std::vector<cv::Mat> left, right;  // one per capture that had that image
  std::vector<cv::Mat> surveys;      // one per survey that returned an image

  // Takes m if it is one of the log's topics (/robot/port, the raw images, the survey image).
  void add(const topics::Message& m);
};

// A sink that keeps a PortLog (attach it inline: it must see every message).
class PortLogCollector final : public topics::Sink {
 public:
  std::string name() const override { return "robot port log"; }
  bool wants(std::string_view topic) const override;
  void receive(const topics::Message& m) override;
  PortLog take();

 private:
  std::mutex mutex_;
  PortLog log_;
};

class ReplayRobot final : public RobotPort {
 public:
  // `diverged` is told once, with where and why, when the replay stops matching the log.
  // Throws std::invalid_argument when the log has no calls (nothing was recorded).
  explicit ReplayRobot(PortLog log, std::function<void(const std::string&)> diverged = {});

  double now_s() const override;
  void wait_until(double t_s) override;
  HeadLimits head_limits() override;
  double saccade(const common::HeadAngles& target) override;
  common::HeadAngles head_angles() const override;
  double wheelbase_m() override;
  void drive(double steering_rad, double speed_mps) override;
  void stop() override;
  common::GroundPose odometry() const override;
  vision::StereoFrame capture() override;
  std::optional<common::GroundPose> true_pose() const override;
  std::optional<Eigen::Vector3d> true_point_at_left(const Eigen::Vector2d& px) const override;
  std::optional<cv::Mat> surveyed_left_image(const common::GroundPose& from,
                                             const common::HeadAngles& q) override;
  std::string describe() const override;

  // Whether every call so far was answered from the log in order (an exact replay).
  bool exact() const { return !diverged_; }
  std::size_t calls_answered() const { return next_; }
  // The robot's time as the replay last told it (no call of the log is taken).
  double time_s() const { return t_; }
  // Called with the robot's time after each wait_until: where a replay's --realtime paces.
  void on_wait(std::function<void(double)> paced) { on_wait_ = std::move(paced); }

 private:
  // The next call of the log if it is `kind` with these args (and not yet diverged); otherwise
  // marks the replay diverged and returns nullptr. Rethrows what the robot threw there.
  const topics::PortCall* next(std::uint8_t kind, const std::vector<double>& args) const;
  void diverge(const std::string& why) const;
  // The last call of `kind` recorded at or before time t (the first after, if none), or null.
  const topics::PortCall* at_time(std::uint8_t kind, double t) const;

  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  PortLog log_;
  std::function<void(const std::string&)> on_diverged_;
  std::function<void(double)> on_wait_;
  std::vector<std::pair<std::size_t, std::size_t>> images_;   // per call: left, right image
  std::map<std::uint8_t, std::vector<std::size_t>> by_kind_;  // returned calls, in time order
  mutable std::size_t next_ = 0;
  mutable bool diverged_ = false;
  mutable double t_ = 0.0;
  std::size_t capture_from_ = 0;  // calls before this one's captures were returned
  std::size_t surveys_used_ = 0;
  common::HeadAngles head_;  // the last commanded, once diverged
  std::optional<HeadLimits> limits_;
};

}  // namespace vergence::robot
