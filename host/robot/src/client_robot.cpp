#include "vergence/robot/client_robot.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <tuple>
#include <utility>

#include "headlink/faults.hpp"
#include "headlink/messages.hpp"
#include "headlink/units.hpp"
#include "vergence/link/motion.hpp"
#include "vergence/robot/head_params.hpp"

namespace vergence::robot {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::array<const char*, 4> kHeadAxisNames{"pan", "elevation", "vergence_left",
                                                    "vergence_right"};

using headlink::units::from_micro;

std::int32_t to_micro(double value) {
  if (const auto wire = headlink::units::to_micro_checked(value)) return *wire;
  throw RobotError{"value " + std::to_string(value) + " is out of the headlink range"};
}

common::HeadAngles head_of(const std::array<std::int32_t, headlink::kAxisCount>& p) {
  return {from_micro(p[0]), from_micro(p[1]), from_micro(p[2]), from_micro(p[3])};
}

using link::enum_name;

bool unhomed(std::uint8_t status) {
  return (headlink::status_faults(status) & headlink::axis_fault::kNotHomed) != 0;
}

// "pan fault (bits 0x4), steering disabled" — the axes that are not as they should be.
std::string describe_axes(const headlink::AxisStates& s, std::size_t count) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i) {
    if (!out.empty()) out += ", ";
    out += enum_name(static_cast<headlink::AxisId>(i)) + " " +
           enum_name(headlink::status_mode(s.status[i]));
    if (const auto f = headlink::status_faults(s.status[i]); f != 0) {
      char bits[16];
      std::snprintf(bits, sizeof bits, "0x%02x", static_cast<unsigned>(f));
      out += std::string{" (fault bits "} + bits + ")";
    }
  }
  return out;
}

}  // namespace

struct ClientRobot::Telemetry {
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::optional<headlink::AxisStates> axes;
  std::optional<headlink::Odometry> odometry;
  std::optional<headlink::CaptureEvent> capture;
  Clock::time_point capture_time{};
  std::uint64_t axis_count = 0;
  std::uint64_t odometry_count = 0;
  std::uint64_t capture_count = 0;
  std::uint64_t lost = 0;
  // Arrival of the latest AxisStates or Odometry: the node is lost when this is too old.
  Clock::time_point last_telemetry{};
  std::optional<headlink::NodeStatus> status;
  std::uint64_t status_count = 0;
  std::string faults;  // the faults raised since the start, for messages ("drive following_error")

  // Waits until pred() holds under the lock (or the deadline passes); returns pred().
  template <class Pred>
  bool wait_until(Clock::time_point deadline, Pred pred) {
    std::unique_lock lock{mutex};
    return changed.wait_until(lock, deadline, pred);
  }
};

ClientRobot::ClientRobot(link::Client& client, vision::CameraSource& cameras,
                         ClientRobotOptions options)
    : client_(client),
      cameras_(cameras),
      options_(options),
      telemetry_(std::make_shared<Telemetry>()) {
  if (!client_.connected()) throw RobotError{"the headlink client is not connected"};
  // The callbacks run on the client's receiver thread and may still be running when the robot
  // is gone (unsubscribe does not wait for them): they own the telemetry with the robot.
  const std::shared_ptr<Telemetry> t = telemetry_;
  subscriptions_.push_back(client_.subscribe<headlink::AxisStates>(
      [t](const headlink::AxisStates& m, const link::TelemetryMeta& meta) {
        {
          std::lock_guard lock{t->mutex};
          t->axes = m;
          ++t->axis_count;
          t->lost += meta.lost_before;
          t->last_telemetry = Clock::now();
        }
        t->changed.notify_all();
      }));
  subscriptions_.push_back(client_.subscribe<headlink::Odometry>(
      [t](const headlink::Odometry& m, const link::TelemetryMeta& meta) {
        {
          std::lock_guard lock{t->mutex};
          t->odometry = m;
          ++t->odometry_count;
          t->lost += meta.lost_before;
          t->last_telemetry = Clock::now();
        }
        t->changed.notify_all();
      }));
  subscriptions_.push_back(client_.subscribe<headlink::CaptureEvent>(
      [t](const headlink::CaptureEvent& m, const link::TelemetryMeta& meta) {
        {
          std::lock_guard lock{t->mutex};
          t->capture = m;
          t->capture_time = meta.host_time;
          ++t->capture_count;
        }
        t->changed.notify_all();
      }));

  subscriptions_.push_back(client_.subscribe<headlink::NodeStatus>(
      [t](const headlink::NodeStatus& m, const link::TelemetryMeta&) {
        {
          std::lock_guard lock{t->mutex};
          t->status = m;
          ++t->status_count;
        }
        t->changed.notify_all();
      }));

  subscriptions_.push_back(client_.subscribe<headlink::FaultReport>(
      [t](const headlink::FaultReport& m, const link::TelemetryMeta&) {
        if (!m.active) return;
        const std::string what =
            (m.axis < headlink::kAxisCount ? enum_name(static_cast<headlink::AxisId>(m.axis)) + " "
                                           : std::string{"node "}) +
            enum_name(m.code) + " (detail " + std::to_string(m.detail) + ")";
        std::lock_guard lock{t->mutex};
        if (t->faults.size() < 400) t->faults += (t->faults.empty() ? "" : ", ") + what;
      }));

  try {
    Telemetry& tm = *telemetry_;
    // 1. Telemetry: the pipeline cannot run blind.
    if (!tm.wait_until(Clock::now() + options_.telemetry_timeout,
                       [&] { return tm.axes.has_value() && tm.odometry.has_value(); })) {
      std::lock_guard lock{tm.mutex};
      throw RobotError{std::string{"no "} + (tm.axes ? "Odometry" : "AxisStates") +
                       " telemetry from the head controller within " +
                       std::to_string(options_.telemetry_timeout.count()) +
                       " ms (is the stream switched off? see `vergence head monitor`)"};
    }
    {
      std::lock_guard lock{tm.mutex};
      for (const auto axis : {headlink::AxisId::steering, headlink::AxisId::drive})
        if (headlink::status_mode(tm.axes->status[static_cast<std::size_t>(axis)]) ==
            headlink::AxisMode::absent)
          throw RobotError{"the head controller has no " + enum_name(axis) +
                           " axis: `vergence run` needs the base as well as the head"};
    }

    make_ready();
  } catch (...) {
    for (const int id : subscriptions_)
      client_.unsubscribe(id);
    throw;
  }
  epoch_ = Clock::now();
}

namespace {

// "watchdog_expired, following_error": the names of the fault bits of NodeStatus::active_faults.
std::string fault_names(std::uint32_t bits) {
  return std::string{headlink::active_fault_names(bits).view()};
}

constexpr std::uint32_t fault_bit(headlink::FaultCode c) {
  return 1U << static_cast<unsigned>(c);
}

}  // namespace

// Steps 2 to 5 of the constructor, again after a pause for a lost link (the node may have
// rebooted, and its watchdog has latched): clear the watchdog fault, enable, home, hold.
void ClientRobot::make_ready() {
  Telemetry& tm = *telemetry_;
  const auto deadline = Clock::now() + options_.ready_timeout;
  const auto head_state = [&](auto per_axis) {
    for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i)
      if (!per_axis(tm.axes->status[i])) return false;
    return true;
  };
  const auto any_fault = [&] {
    for (std::size_t i = 0; i < headlink::kAxisCount; ++i)
      if (headlink::status_mode(tm.axes->status[i]) == headlink::AxisMode::fault) return true;
    return false;
  };
  const auto holding = [](std::uint8_t s) {
    return headlink::status_mode(s) == headlink::AxisMode::holding && !unhomed(s);
  };
  const auto faulted = [&] {
    std::lock_guard lock{tm.mutex};
    return any_fault();
  };
  const auto fail = [&](const std::string& what) {
    std::lock_guard lock{tm.mutex};
    return RobotError{what + " (axes: " + describe_axes(*tm.axes, headlink::kAxisCount) + ")"};
  };

  // 2. A watchdog fault that the previous session left (every session's end lets the node's
  //    heartbeat watchdog expire and latch it) is cleared, as `vergence head move` does; any
  //    other latched fault is the user's to look at, and refused here by name.
  clear_left_watchdog_fault();

  // 3. Enable: homed axes start holding, unhomed ones say so (and stay disabled).
  // The node refuses the request as a whole only if no axis could take it (all unhomed).
  std::string enable_refusal;
  try {
    client_.enable_axes(headlink::kAllAxes, true);
  } catch (const link::ClientError& e) {
    if (e.kind() != link::ClientError::Kind::refused) throw;
    enable_refusal = std::string{": "} + e.what();
  }
  const auto enabled_or_unhomed = [&] {
    return any_fault() || head_state([](std::uint8_t s) {
             return headlink::status_mode(s) == headlink::AxisMode::holding || unhomed(s);
           });
  };
  if (!tm.wait_until(deadline, enabled_or_unhomed) || faulted())
    throw fail("the head did not enable" + enable_refusal);

  // 4. Home where the node says it is needed; homing ends with the axes idle: enable again.
  bool need_homing = false;
  {
    std::lock_guard lock{tm.mutex};
    need_homing = !head_state([](std::uint8_t s) { return !unhomed(s); });
  }
  if (need_homing) {
    client_.home_axes(headlink::kHeadAxes);
    const auto homed = [&] {
      return any_fault() || head_state([](std::uint8_t s) {
               return !unhomed(s) && headlink::status_mode(s) != headlink::AxisMode::homing;
             });
    };
    if (!tm.wait_until(deadline, homed) || faulted())
      throw fail("the head did not finish homing within " +
                 std::to_string(options_.ready_timeout.count() / 1000) + " s");
    client_.enable_axes(headlink::kAllAxes, true);
  }

  // 5. Ready: every head axis homed and holding.
  if (!tm.wait_until(deadline, [&] { return any_fault() || head_state(holding); }) || faulted())
    throw fail("the head is not holding after enabling" +
               std::string{need_homing ? " and homing" : ""});
}

void ClientRobot::clear_left_watchdog_fault() {
  Telemetry& tm = *telemetry_;
  // The node's status (10 Hz) says which faults are latched.
  const auto status_after = [&](std::uint64_t count) {
    if (!tm.wait_until(Clock::now() + options_.telemetry_timeout,
                       [&] { return tm.status_count > count; }))
      throw RobotError{"no NodeStatus from the head controller within " +
                       std::to_string(options_.telemetry_timeout.count()) +
                       " ms (is the stream switched off? see `vergence head monitor`)"};
    std::lock_guard lock{tm.mutex};
    return std::pair{tm.status->active_faults, tm.status_count};
  };
  std::uint64_t seen = 0;
  {
    std::lock_guard lock{tm.mutex};
    seen = tm.status_count;
  }
  auto [faults, count] = status_after(seen);  // a fresh one (after a pause: not the old one)
  if ((faults & fault_bit(headlink::FaultCode::watchdog_expired)) != 0) {
    // The node refuses the clear until it has heard this session's heartbeats within its
    // timeout: a refusal is retried for a few heartbeat periods before it stands.
    for (int attempt = 0;; ++attempt) {
      try {
        client_.fault_clear(static_cast<std::uint16_t>(headlink::FaultCode::watchdog_expired));
        break;
      } catch (const link::ClientError& e) {
        if (e.kind() != link::ClientError::Kind::refused || attempt >= 5)
          throw RobotError{std::string{"cannot clear the watchdog fault the last session left: "} +
                           e.what()};
        std::this_thread::sleep_for(std::chrono::milliseconds{50});
      }
    }
    std::tie(faults, count) = status_after(count);
  }
  faults &= ~fault_bit(headlink::FaultCode::watchdog_expired);
  if (faults != 0)
    throw RobotError{"the head controller has latched faults: " + fault_names(faults) +
                     "; see `vergence head faults`, and clear them with `vergence head faults "
                     "--clear` once their cause is gone"};
}

std::string ClientRobot::link_lost_message(double silent_s, const std::string& why) const {
  char text[256];
  std::snprintf(text, sizeof text,
                "lost the head controller on %s at t = %.2f s: no telemetry for %.2f s",
                client_.channel().transport().name().c_str(), now_s(), silent_s);
  return std::string{text} + (why.empty() ? "" : " (" + why + ")") +
         " (is the node powered, its cable or the emulator still there? `vergence head monitor` "
         "shows when it answers again)";
}

bool ClientRobot::check_link(const link::ClientError* error) {
  Clock::time_point last;
  {
    std::lock_guard lock{telemetry_->mutex};
    last = telemetry_->last_telemetry;
  }
  const auto silent = Clock::now() - last;
  // The transport itself reporting the link down (a closed pty, an unplugged adapter) is a
  // loss at once; a refusal or a late answer is one only when the telemetry has stopped too.
  const bool down = error != nullptr && error->kind() == link::ClientError::Kind::link;
  if (down || silent > options_.link_timeout) {
    const double s = std::chrono::duration<double>(silent).count();
    const std::string message = link_lost_message(s, down ? error->what() : std::string{});
    if (!options_.pause_on_link_loss) throw LinkLost{message, now_s(), s};
    pause_until_back(message, s);
    return true;
  }
  return false;
}

void ClientRobot::pause_until_back(const std::string& message, double silent_s) {
  const double at_s = now_s();
  const auto paused = Clock::now();
  std::fprintf(stderr, "\nrun: %s: paused (--on-link-loss pause) until it answers again\n",
               message.c_str());
  Telemetry& t = *telemetry_;
  {
    std::unique_lock lock{t.mutex};
    // Back when telemetry arrives again; a stop request (SIGINT/SIGTERM) ends the wait, and the
    // run with it, as a lost link would have.
    while (!t.changed.wait_for(lock, std::chrono::milliseconds{100},
                               [&] { return t.last_telemetry > paused; })) {
      if (options_.stop_requested && options_.stop_requested())
        throw LinkLost{message, at_s, silent_s};
    }
  }
  // The node's watchdog has stopped every axis and latched its fault (or the node rebooted):
  // make the head ready again, and send the base's commands afresh.
  // A node catching up after a stall may latch its watchdog again while it is being made
  // ready: a few tries before the pause ends the run as a lost link would have.
  for (int attempt = 1;; ++attempt) {
    try {
      make_ready();
      break;
    } catch (const std::exception& e) {  // RobotError, link::ClientError
      if (attempt >= 3)
        throw LinkLost{message + "; it answered again, but the head did not get ready: " + e.what(),
                       at_s, silent_s};
    }
  }
  last_steer_urad_ = std::numeric_limits<std::int32_t>::min();
  last_speed_umps_ = std::numeric_limits<std::int32_t>::min();
  const double s = std::chrono::duration<double>(Clock::now() - paused).count();
  ++link_pauses_;
  link_paused_s_ += s;
  std::fprintf(stderr, "run: the head controller is back after %.1f s; the run goes on\n", s);
}

ClientRobot::~ClientRobot() {
  try {
    if (last_speed_umps_ != 0) client_.set_velocity(headlink::AxisId::drive, 0);
  } catch (const std::exception&) {
    // Best effort: without a heartbeat the node stops the base by itself.
  }
  for (const int id : subscriptions_)
    client_.unsubscribe(id);
}

double ClientRobot::now_s() const {
  return std::chrono::duration<double>(Clock::now() - epoch_).count();
}

void ClientRobot::wait_until(double t_s) {
  const auto target =
      epoch_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>{t_s});
  Telemetry& t = *telemetry_;
  std::unique_lock lock{t.mutex};
  // Each message moves the moment of silence on; wake at the target or when the link has been
  // silent for the timeout, whichever comes first.
  for (;;) {
    const auto silent_from = t.last_telemetry + options_.link_timeout;
    const auto now = Clock::now();
    if (now > silent_from) {
      lock.unlock();
      check_link();  // throws LinkLost, or pauses until the node is back
      lock.lock();
      continue;
    }
    if (now >= target) return;
    t.changed.wait_until(lock, std::min(target, silent_from + std::chrono::milliseconds{1}));
  }
}

HeadLimits ClientRobot::head_limits() {
  const auto get = [this](const char* axis, const char* name) {
    const auto id = head_param_id(axis, name);
    if (!id) throw RobotError{std::string{"the firmware has no parameter "} + axis + "." + name};
    const headlink::ParamValue v = client_.param_get(*id);
    if (v.type != headlink::ParamType::float32)
      throw RobotError{std::string{"parameter "} + axis + "." + name + " is not a float32"};
    return static_cast<double>(std::bit_cast<float>(v.raw));
  };
  HeadLimits h;
  h.pan = {get("pan", "max_velocity_rad_s"), get("pan", "max_accel_rad_s2")};
  h.elevation = {get("elevation", "max_velocity_rad_s"), get("elevation", "max_accel_rad_s2")};
  h.vergence = {get("vergence_left", "max_velocity_rad_s"),
                get("vergence_left", "max_accel_rad_s2")};
  h.servo_rate_hz = options_.servo_rate_hz;
  return h;
}

double ClientRobot::wheelbase_m() {
  const auto id = node_param_id("wheelbase_m");
  if (!id) throw RobotError{"the firmware has no parameter wheelbase_m"};
  const headlink::ParamValue v = client_.param_get(*id);
  if (v.type != headlink::ParamType::float32)
    throw RobotError{"parameter wheelbase_m is not a float32"};
  return static_cast<double>(std::bit_cast<float>(v.raw));
}

void ClientRobot::set_head_limits(double max_velocity_rad_s, double max_accel_rad_s2) {
  for (const char* axis : kHeadAxisNames) {
    const auto v = head_param_id(axis, "max_velocity_rad_s");
    const auto a = head_param_id(axis, "max_accel_rad_s2");
    if (!v || !a) throw RobotError{"the firmware has no planner limit parameters"};
    client_.param_set(*v, headlink::ParamType::float32,
                      std::bit_cast<std::uint32_t>(static_cast<float>(max_velocity_rad_s)));
    client_.param_set(*a, headlink::ParamType::float32,
                      std::bit_cast<std::uint32_t>(static_cast<float>(max_accel_rad_s2)));
  }
}

double ClientRobot::saccade(const common::HeadAngles& q) {
  check_motion_allowed();
  const std::array<std::int32_t, headlink::kHeadAxisCount> target{
      to_micro(q.pan_rad), to_micro(q.elevation_rad), to_micro(q.vergence_left_rad),
      to_micro(q.vergence_right_rad)};
  try {
    const link::SaccadePlan plan = client_.saccade(headlink::kHeadAxes, target);
    ++saccades_planned_;
    return from_micro(plan.duration_us);
  } catch (const link::ClientError& e) {
    check_link(&e);       // not answered because the node is gone: LinkLost ends the run
    ++saccades_refused_;  // outside the soft limits, or not answered: the caller decides
    check_head_faults();  // refused because a head axis faulted: HeadFaulted ends the run
    throw;
  }
}

void ClientRobot::check_head_faults() {
  std::string faulted;
  std::string faults;
  {
    std::lock_guard lock{telemetry_->mutex};
    if (!telemetry_->axes) return;
    for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i) {
      if (headlink::status_mode(telemetry_->axes->status[i]) != headlink::AxisMode::fault) continue;
      faulted += (faulted.empty() ? "" : ", ") + enum_name(static_cast<headlink::AxisId>(i));
    }
    faults = telemetry_->faults;
  }
  if (faulted.empty()) return;
  char when[32];
  std::snprintf(when, sizeof when, "%.2f", now_s());
  throw HeadFaulted{"the head controller faulted at t = " + std::string{when} + " s: " + faulted +
                        " in fault" + (faults.empty() ? "" : " (" + faults + ")") +
                        "; `vergence head faults` shows them, `--clear` clears them once their "
                        "cause is gone",
                    now_s()};
}

common::HeadAngles ClientRobot::head_angles() const {
  std::lock_guard lock{telemetry_->mutex};
  return telemetry_->axes ? head_of(telemetry_->axes->position) : common::HeadAngles{};
}

template <class F>
void ClientRobot::command(const char* what, F&& f) {
  try {
    f();
  } catch (const link::ClientError& e) {
    // Not answered because the node is gone: LinkLost ends the run, or after a pause until the
    // node was back, the command is sent once more.
    if (check_link(&e)) return command(what, f);
    std::string faults;
    {
      std::lock_guard lock{telemetry_->mutex};
      faults = telemetry_->faults;
    }
    throw RobotError{std::string{what} + ": " + e.what() +
                     (faults.empty() ? "" : "; faults raised during the run: " + faults)};
  }
}

void ClientRobot::drive(double steering_rad, double speed_mps) {
  check_motion_allowed();
  const std::int32_t steer = to_micro(steering_rad);
  const std::int32_t speed = to_micro(speed_mps);
  if (steer != last_steer_urad_) {
    command("steering", [&] { client_.move_axis(headlink::AxisId::steering, steer); });
    last_steer_urad_ = steer;
  }
  if (speed != last_speed_umps_) {
    command("drive", [&] { client_.set_velocity(headlink::AxisId::drive, speed); });
    last_speed_umps_ = speed;
  }
}

void ClientRobot::stop() {
  if (last_speed_umps_ != 0) {
    command("stop", [&] { client_.set_velocity(headlink::AxisId::drive, 0); });
    last_speed_umps_ = 0;
  }
}

common::GroundPose ClientRobot::odometry() const {
  std::lock_guard lock{telemetry_->mutex};
  if (!telemetry_->odometry) return {};
  const auto& o = *telemetry_->odometry;
  return {from_micro(o.x_um), from_micro(o.z_um), from_micro(o.heading_urad)};
}

void ClientRobot::check_motion_allowed() const {
  if (options_.motion_allowed && !options_.motion_allowed()) {
    throw EmergencyStop{"the e-stop is engaged (every axis was quick-stopped)"};
  }
}

vision::StereoFrame ClientRobot::capture() {
  if (options_.trigger) options_.trigger();
  std::optional<vision::StereoFrame> next = cameras_.next();
  if (!next) throw CamerasEnded{cameras_.describe() + " has no more frames"};
  vision::StereoFrame f = std::move(*next);
  const Clock::time_point arrived = Clock::now();
  f.time_s = std::chrono::duration<double>(arrived - epoch_).count();
  Telemetry& t = *telemetry_;
  const auto paired = [&] {
    return t.capture && t.capture_time + options_.capture_pairing >= arrived &&
           t.capture_time <= arrived + options_.capture_pairing;
  };
  std::unique_lock lock{t.mutex};
  // A node that triggers the cameras may report the edge a little after the frame is here;
  // one that never sent a CaptureEvent has no trigger line: do not wait for it.
  if (!paired() && t.capture_count > 0)
    t.changed.wait_until(lock, arrived + options_.capture_pairing, paired);
  if (paired()) {
    f.joints = head_of(t.capture->position);
    f.joints_latched = true;
    ++frames_latched_;
  } else {
    f.joints = t.axes ? head_of(t.axes->position) : common::HeadAngles{};
    f.joints_latched = false;
  }
  ++frames_;
  lock.unlock();
  check_link();  // frames without the head controller are not measurements
  return f;
}

std::string ClientRobot::describe() const {
  const headlink::Hello h = client_.node_hello();
  return "robot: head controller node " + std::to_string(h.node_id) + " (firmware " +
         std::to_string(h.firmware_major) + "." + std::to_string(h.firmware_minor) + "." +
         std::to_string(h.firmware_patch) + ") on " + client_.channel().transport().name() +
         ", cameras " + cameras_.describe();
}

ClientRobotStats ClientRobot::stats() const {
  ClientRobotStats s;
  s.saccades_planned = saccades_planned_;
  s.saccades_refused = saccades_refused_;
  s.frames = frames_;
  s.frames_latched = frames_latched_;
  std::lock_guard lock{telemetry_->mutex};
  s.axis_states = telemetry_->axis_count;
  s.odometry = telemetry_->odometry_count;
  s.telemetry_lost = telemetry_->lost;
  s.link_pauses = link_pauses_;
  s.link_paused_s = link_paused_s_;
  return s;
}

}  // namespace vergence::robot
