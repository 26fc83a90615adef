// The real robot of `vergence run`: the head controller through a connected headlink Client
// (CAN, USB or a serial line, or vergence-hil on a pty) and the stereo cameras through a
// CameraSource (VideoCapture devices, video files or image sequences).
//
// Time is the host's steady clock since the robot was ready: wait_until() sleeps. Telemetry
// (AxisStates, Odometry, CaptureEvent) arrives on the client's receiver thread and is kept,
// the latest of each, behind a mutex. A frame carries the head angles the firmware latched at
// the camera trigger when a CaptureEvent arrived within `capture_pairing` of the frame, and
// otherwise the angles of the latest AxisStates (joints_latched = false).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "vergence/link/client.hpp"
#include "vergence/robot/robot_port.hpp"
#include "vergence/vision/sources.hpp"

namespace vergence::robot {

class RobotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ClientRobotOptions {
  // From enabling the axes until the head is homed and holding (homing included).
  std::chrono::milliseconds ready_timeout{20'000};
  // Until the first AxisStates and Odometry after construction.
  std::chrono::milliseconds telemetry_timeout{2'000};
  // A CaptureEvent this close (host arrival time) to a frame's is the frame's trigger.
  std::chrono::milliseconds capture_pairing{50};
  // The link is lost when no AxisStates or Odometry arrived for this long (the client's own
  // "node offline" time, headlink::kNodeOfflineAfterUs; the node streams them at 200 Hz):
  // wait_until(), capture() and refused commands then throw LinkLost.
  std::chrono::milliseconds link_timeout{headlink::kNodeOfflineAfterUs / 1000};
  // What a lost link does. false (`--on-link-loss stop`): throw LinkLost, the run ends. true
  // (`pause`): wait until telemetry is back, make the head ready again (clear the watchdog
  // fault, enable, home if needed: the constructor's steps) and go on; `stop_requested`
  // returning true ends the wait with LinkLost.
  bool pause_on_link_loss = false;
  std::function<bool()> stop_requested;
  // The head controller's servo rate, for the host's copy of its saccade planner (the node
  // does not report it as a parameter).
  double servo_rate_hz = 10'000.0;
  // False while the robot's e-stop is engaged (EstopGuard::motion_allowed): drive() and
  // saccade() then throw EmergencyStop instead of commanding motion. Empty: always allowed.
  std::function<bool()> motion_allowed;
  // Fires the camera trigger (a GPIO pulse: the cameras expose and the firmware latches the
  // head's angles on the same edge) before each frame is taken. Empty: free-running cameras.
  std::function<void()> trigger;
};

// Counters of the session, for the summary and the tests.
struct ClientRobotStats {
  std::uint64_t saccades_planned = 0;  // answered with a SaccadePlanned
  std::uint64_t saccades_refused = 0;  // refused by the node (or not answered)
  std::uint64_t frames = 0;
  std::uint64_t frames_latched = 0;  // paired with a CaptureEvent
  std::uint64_t axis_states = 0;     // AxisStates received
  std::uint64_t odometry = 0;        // Odometry received
  std::uint64_t telemetry_lost = 0;  // AxisStates and Odometry missing by sequence number
  std::uint64_t link_pauses = 0;     // pauses for a lost link (pause_on_link_loss)
  double link_paused_s = 0.0;        // their total length
};

class ClientRobot final : public RobotPort {
 public:
  // Subscribes to the telemetry, clears the watchdog fault a previous session left (any other
  // latched fault is refused, by name), enables every axis, homes the head if the node says it
  // is not homed and waits (bounded) until it holds. Throws RobotError naming what did not happen,
  // or the client's ClientError. `client` must be connected; both must outlive the robot.
  ClientRobot(link::Client& client, vision::CameraSource& cameras, ClientRobotOptions options = {});
  // Stops the base (best effort) and unsubscribes.
  ~ClientRobot() override;
  ClientRobot(const ClientRobot&) = delete;
  ClientRobot& operator=(const ClientRobot&) = delete;

  double now_s() const override;
  void wait_until(double t_s) override;
  HeadLimits head_limits() override;
  double saccade(const common::HeadAngles& target) override;
  common::HeadAngles head_angles() const override;
  // Throw RobotError when the node refuses (the message names the faults it reported).
  double wheelbase_m() override;  // the node's parameter, read each time it is asked
  void drive(double steering_rad, double speed_mps) override;
  void stop() override;
  common::GroundPose odometry() const override;
  // Throws CamerasEnded when the camera source has ended (a video file or image sequence).
  vision::StereoFrame capture() override;
  std::string describe() const override;

  // Writes head planner limits (all four head axes) into the node's parameters (RAM only).
  void set_head_limits(double max_velocity_rad_s, double max_accel_rad_s2);

  ClientRobotStats stats() const;
  // The steady-clock time now_s() counts from (the robot was ready).
  std::chrono::steady_clock::time_point epoch() const { return epoch_; }

 private:
  struct Telemetry;
  // Clears the watchdog_expired fault a previous session left; throws RobotError naming any
  // other latched fault.
  void clear_left_watchdog_fault();
  // Throws HeadFaulted when the latest AxisStates show a head axis in fault.
  void check_head_faults();
  // When nothing arrived from the node for options_.link_timeout, or `error` (a failed command)
  // says the transport is down: throws LinkLost, or with pause_on_link_loss waits until the
  // node is back and returns true. False: the link is fine.
  bool check_link(const link::ClientError* error = nullptr);
  void pause_until_back(const std::string& message, double silent_s);
  void make_ready();
  std::string link_lost_message(double silent_s, const std::string& why) const;
  // Throws EmergencyStop while options_.motion_allowed says no.
  void check_motion_allowed() const;
  // Runs a base command; a refusal becomes a RobotError naming the faults the node reported.
  template <class F>
  void command(const char* what, F&& f);
  link::Client& client_;
  vision::CameraSource& cameras_;
  ClientRobotOptions options_;
  std::shared_ptr<Telemetry> telemetry_;  // shared with the subscriber callbacks
  std::vector<int> subscriptions_;
  std::chrono::steady_clock::time_point epoch_;
  std::int32_t last_steer_urad_ = 0;
  std::int32_t last_speed_umps_ = 0;
  std::uint64_t saccades_planned_ = 0;
  std::uint64_t saccades_refused_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t frames_latched_ = 0;
  std::uint64_t link_pauses_ = 0;
  double link_paused_s_ = 0.0;
};

}  // namespace vergence::robot
