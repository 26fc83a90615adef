#include "vergence/sim/sim_robot.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <thread>

#include "headlink/messages.hpp"
#include "headlink/units.hpp"
#include "vergence/emulator/core_firmware.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/emulator/stream_bridge.hpp"
#include "vergence/fw/params.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/robot/head_params.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/inprocess.hpp"
#include "vergence/world/renderer.hpp"
#include "vergence/world/rig.hpp"

namespace vergence::sim {

using robot::head_param_id;
using robot::HeadLimits;

namespace {

constexpr std::uint8_t kNode = headlink::kDefaultHeadNodeId;
constexpr std::uint64_t kPumpEveryUs = 1000;        // the host looks at the link every 1 ms
constexpr std::uint64_t kReplyTimeoutUs = 200'000;  // a command not answered in 200 ms fails

// The pipeline's own numbers, always inside the wire's range.
using headlink::units::from_micro;
constexpr auto to_micro = headlink::units::to_micro_saturated;

}  // namespace

// The robot with its wheel slip noise scaled (a slippery floor, for the scenarios that need
// odometry to drift visibly).
static plant::RobotParams scaled_slip(plant::RobotParams robot, double scale) {
  robot.vehicle.slip.longitudinal_sigma_sqrt_m *= scale;
  robot.vehicle.slip.heading_sigma_rad_per_sqrt_m *= scale;
  return robot;
}

struct SimRobot::Impl {
  explicit Impl(const SimRobotOptions& o)
      : robot(scaled_slip(emulator::with_seed(plant::load_robot_config(o.robot_file), o.seed),
                          o.slip_scale)),
        emu(robot, make_options(o),
            emulator::core_firmware(emulator::controller_config_for(robot), nullptr,
                                    fw::NodeIdentity{.node_id = kNode})),
        pipe(transport::make_in_process_stream_pair()),
        bridge(*pipe.b, emu.link(), kNode),
        channel(transport::make_stream_channel(*pipe.a)),
        scene(world::load_scene(o.world_file.string())),
        rig(world::load_head_rig(o.head_geometry_file.string())),
        renderer(scene, render_options(o)) {
    for (const char* name : {"pan", "elevation", "vergence_left", "vergence_right"}) {
      const auto index = emu.plant().find_axis(name);
      if (!index) throw SimError{"the robot file has no head axis '" + std::string{name} + "'"};
      head_axis.push_back(*index);
    }
    if (!emu.plant().has_vehicle()) throw SimError{"the robot file describes no vehicle"};
  }

  static emulator::EmulatorOptions make_options(const SimRobotOptions& o) {
    emulator::EmulatorOptions e;
    e.seed = o.seed;
    return e;
  }
  static world::RenderOptions render_options(const SimRobotOptions& o) {
    world::RenderOptions r;
    r.noise_sigma = o.render_noise_sigma;
    r.seed = o.seed;
    return r;
  }

  // --- lockstep link ------------------------------------------------------------------------
  void pump() {
    const std::uint64_t now = emu.now_us();
    bridge.pump(now);
    transport::ReceivedMessage m;
    while (channel->receive(m, transport::Duration::zero()) == transport::IoStatus::ok)
      handle(m);
    if (now >= next_heartbeat_us) {
      headlink::Heartbeat hb;
      hb.seq = heartbeat_seq++;
      (void)channel->send_message(hb, kNode, transport::Duration::zero());
      next_heartbeat_us = now + headlink::kHeartbeatPeriodUs;
      bridge.pump(now);
    }
  }

  void advance_us(std::uint64_t dt_us) {
    const std::uint64_t end = emu.now_us() + dt_us;
    while (emu.now_us() < end) {
      emu.step();
      if (emu.now_us() >= next_pump_us) {
        pump();
        next_pump_us = emu.now_us() + kPumpEveryUs;
        if (realtime)
          std::this_thread::sleep_until(wall_start + std::chrono::microseconds{emu.now_us()});
      }
    }
  }

  template <class T>
  bool decode_as(const transport::ReceivedMessage& m, T& out) {
    return m.message_id == static_cast<std::uint8_t>(T::kInfo.id) &&
           headlink::decode(m.payload, out) == headlink::Error::ok;
  }

  void handle(const transport::ReceivedMessage& m) {
    headlink::AxisStates axes;
    headlink::Odometry odo;
    headlink::CaptureEvent cap;
    headlink::Ack ack;
    headlink::SaccadePlanned planned;
    headlink::ParamValue value;
    headlink::Hello hello;
    if (decode_as(m, axes)) {
      if (have_axes && static_cast<std::uint16_t>(axes.seq - latest_axes.seq) > 1)
        lost += static_cast<std::uint16_t>(axes.seq - latest_axes.seq) - 1U;
      latest_axes = axes;
      have_axes = true;
    } else if (decode_as(m, odo)) {
      latest_odometry = odo;
    } else if (decode_as(m, cap)) {
      latest_capture = cap;
    } else if (decode_as(m, ack)) {
      replies[ack.tag] = m;
    } else if (decode_as(m, planned)) {
      replies[planned.tag] = m;
    } else if (decode_as(m, value)) {
      replies[value.tag] = m;
    } else if (decode_as(m, hello)) {
      node_hello = hello;
    }
  }

  // Sends a command with a fresh tag and advances until its reply arrives.
  template <class Command>
  transport::ReceivedMessage request(Command command, const char* what) {
    command.tag = next_tag++;
    if (next_tag == 0) next_tag = 1;
    if (channel->send_message(command, kNode, transport::Duration::zero()) !=
        transport::IoStatus::ok)
      throw SimError{std::string{what} + ": the link refused the command"};
    const std::uint64_t deadline = emu.now_us() + kReplyTimeoutUs;
    while (emu.now_us() < deadline) {
      advance_us(kPumpEveryUs);
      if (auto it = replies.find(command.tag); it != replies.end()) {
        transport::ReceivedMessage reply = std::move(it->second);
        replies.erase(it);
        return reply;
      }
    }
    throw SimError{std::string{what} + ": the emulated head controller did not answer in 200 ms"};
  }

  void expect_ok(const transport::ReceivedMessage& reply, const char* what) {
    headlink::Ack ack;
    if (!decode_as(reply, ack)) throw SimError{std::string{what} + ": unexpected reply"};
    if (ack.code != headlink::AckCode::ok)
      throw SimError{std::string{what} + " refused: " +
                     std::string{headlink::EnumTraits<headlink::AckCode>::kNames.at(
                         static_cast<std::size_t>(ack.code))}};
  }

  headlink::ParamValue param(std::uint16_t id, std::optional<float> set) {
    transport::ReceivedMessage reply;
    if (set) {
      headlink::ParamSet s;
      s.param_id = id;
      s.type = headlink::ParamType::float32;
      s.raw = std::bit_cast<std::uint32_t>(*set);
      reply = request(s, "ParamSet");
    } else {
      headlink::ParamGet g;
      g.param_id = id;
      reply = request(g, "ParamGet");
    }
    headlink::ParamValue v;
    if (!decode_as(reply, v)) throw SimError{"parameter request: unexpected reply"};
    if (v.error != headlink::ParamError::ok)
      throw SimError{"parameter 0x" + std::to_string(id) + " refused"};
    return v;
  }

  double float_param(const char* axis, const char* name) {
    const auto id = head_param_id(axis, name);
    if (!id) throw SimError{std::string{"the firmware has no parameter "} + axis + "." + name};
    return static_cast<double>(std::bit_cast<float>(param(*id, std::nullopt).raw));
  }

  void start() {
    // Boot, handshake.
    advance_us(10'000);
    (void)channel->send_message(headlink::local_hello(), kNode, transport::Duration::zero());
    for (int i = 0; i < 200 && !node_hello; ++i)
      advance_us(kPumpEveryUs);
    if (!node_hello) throw SimError{"the emulated head controller sent no Hello"};
    const headlink::Hello mine = headlink::local_hello();
    if (node_hello->protocol_major != mine.protocol_major ||
        node_hello->schema_hash != mine.schema_hash)
      throw SimError{"the emulated head controller speaks another headlink version"};
    // Enable everything, home the head where it needs it.
    headlink::EnableAxes en;
    en.axis_mask = headlink::kAllAxes;
    en.enable = true;
    expect_ok(request(en, "EnableAxes"), "EnableAxes");
    advance_us(20'000);
    bool unhomed = false;
    for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i)
      unhomed = unhomed || (headlink::status_faults(latest_axes.status[i]) &
                            headlink::axis_fault::kNotHomed) != 0;
    if (unhomed) {
      headlink::HomeAxes home;
      home.axis_mask = headlink::kHeadAxes;
      expect_ok(request(home, "HomeAxes"), "HomeAxes");
      for (int i = 0; i < 150 && !settled_all(); ++i)
        advance_us(100'000);  // ≤ 15 s
      if (!settled_all()) throw SimError{"the emulated head did not finish homing within 15 s"};
    }
    // The head's joint zero is where the firmware homed it (homing "none" takes the power-on
    // position): the rig's geometry is relative to that zero, so the camera truth is the
    // plant's output angle less the offset between the plant and the firmware at rest now.
    advance_us(50'000);
    for (std::size_t i = 0; i < head_axis.size(); ++i)
      joint_zero[i] = emu.plant().axis(head_axis[i]).state().output_angle_rad -
                      from_micro(latest_axes.position[i]);
  }

  bool settled_all() const {
    for (std::size_t a = 0; a < headlink::kHeadAxisCount; ++a)
      if (std::abs(latest_axes.position[a]) >= 2000 ||
          (headlink::status_faults(latest_axes.status[a]) & headlink::axis_fault::kNotHomed) != 0)
        return false;
    return true;
  }

  double true_joint(std::size_t i) {
    return emu.plant().axis(head_axis[i]).state().output_angle_rad - joint_zero[i];
  }

  plant::RobotParams robot;
  emulator::Emulator emu;
  transport::InProcessStreamPair pipe;
  emulator::StreamBridge bridge;
  std::unique_ptr<transport::MessageChannel> channel;
  world::Scene scene;
  world::HeadRig rig;
  world::Renderer renderer;
  std::vector<std::size_t> head_axis;
  std::array<double, 4> joint_zero{};

  bool realtime = false;
  std::chrono::steady_clock::time_point wall_start = std::chrono::steady_clock::now();
  std::uint64_t next_pump_us = 0;
  std::uint64_t next_heartbeat_us = 0;
  std::uint32_t heartbeat_seq = 0;
  std::uint16_t next_tag = 1;
  std::map<std::uint16_t, transport::ReceivedMessage> replies;
  std::optional<headlink::Hello> node_hello;
  headlink::AxisStates latest_axes{};
  bool have_axes = false;
  headlink::Odometry latest_odometry{};
  std::optional<headlink::CaptureEvent> latest_capture;
  std::uint64_t lost = 0;

  std::int32_t last_steer_urad = 0;
  std::int32_t last_speed_umps = 0;

  cv::Mat left_depth;
  Eigen::Isometry3d left_in_world = Eigen::Isometry3d::Identity();
};

SimRobot::SimRobot(const SimRobotOptions& options) : impl_(std::make_unique<Impl>(options)) {
  impl_->realtime = options.realtime;
  impl_->start();
}
SimRobot::~SimRobot() = default;

transport::MessageChannel& SimRobot::channel() {
  return *impl_->channel;
}

headlink::Hello SimRobot::node_hello() const {
  return impl_->node_hello.value_or(headlink::Hello{});
}

double SimRobot::now_s() const {
  return static_cast<double>(impl_->emu.now_us()) * 1e-6;
}

void SimRobot::wait_until(double t_s) {
  const auto target_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  if (target_us > impl_->emu.now_us()) impl_->advance_us(target_us - impl_->emu.now_us());
}

HeadLimits SimRobot::head_limits() {
  HeadLimits h;
  h.pan = {impl_->float_param("pan", "max_velocity_rad_s"),
           impl_->float_param("pan", "max_accel_rad_s2")};
  h.elevation = {impl_->float_param("elevation", "max_velocity_rad_s"),
                 impl_->float_param("elevation", "max_accel_rad_s2")};
  h.vergence = {impl_->float_param("vergence_left", "max_velocity_rad_s"),
                impl_->float_param("vergence_left", "max_accel_rad_s2")};
  h.servo_rate_hz = impl_->robot.simulation.servo_rate_hz;
  return h;
}

double SimRobot::wheelbase_m() {
  // The robot file's vehicle, from which the emulated controller's odometry is configured. Not
  // asked over the link: a request would move the lockstep clock, and the run with it.
  return impl_->robot.vehicle.wheelbase_m;
}

void SimRobot::set_head_limits(double max_velocity_rad_s, double max_accel_rad_s2) {
  for (const char* axis : {"pan", "elevation", "vergence_left", "vergence_right"}) {
    const auto v = head_param_id(axis, "max_velocity_rad_s");
    const auto a = head_param_id(axis, "max_accel_rad_s2");
    if (!v || !a) throw SimError{"the firmware has no planner limit parameters"};
    impl_->param(*v, static_cast<float>(max_velocity_rad_s));
    impl_->param(*a, static_cast<float>(max_accel_rad_s2));
  }
}

double SimRobot::saccade(const common::HeadAngles& q) {
  headlink::Saccade s;
  s.axis_mask = headlink::kHeadAxes;
  s.target = {to_micro(q.pan_rad), to_micro(q.elevation_rad), to_micro(q.vergence_left_rad),
              to_micro(q.vergence_right_rad)};
  const transport::ReceivedMessage reply = impl_->request(s, "Saccade");
  headlink::SaccadePlanned planned;
  if (!impl_->decode_as(reply, planned)) {
    impl_->expect_ok(reply, "Saccade");  // an Ack carries the refusal
    throw SimError{"Saccade: unexpected reply"};
  }
  if (planned.code != headlink::AckCode::ok)
    throw SimError{"Saccade refused: " +
                   std::string{headlink::EnumTraits<headlink::AckCode>::kNames.at(
                       static_cast<std::size_t>(planned.code))}};
  return from_micro(planned.duration_us);
}

common::HeadAngles SimRobot::head_angles() const {
  const auto& p = impl_->latest_axes.position;
  return {from_micro(p[0]), from_micro(p[1]), from_micro(p[2]), from_micro(p[3])};
}

void SimRobot::drive(double steering_rad, double speed_mps) {
  const std::int32_t steer = to_micro(steering_rad);
  const std::int32_t speed = to_micro(speed_mps);
  if (steer != impl_->last_steer_urad) {
    headlink::MoveAxis m;
    m.axis = headlink::AxisId::steering;
    m.target = steer;
    impl_->expect_ok(impl_->request(m, "MoveAxis steering"), "MoveAxis steering");
    impl_->last_steer_urad = steer;
  }
  if (speed != impl_->last_speed_umps) {
    headlink::SetVelocity v;
    v.axis = headlink::AxisId::drive;
    v.velocity = speed;
    impl_->expect_ok(impl_->request(v, "SetVelocity drive"), "SetVelocity drive");
    impl_->last_speed_umps = speed;
  }
}

void SimRobot::stop() {
  drive(from_micro(impl_->last_steer_urad), 0.0);
}

common::GroundPose SimRobot::odometry() const {
  const auto& o = impl_->latest_odometry;
  return {from_micro(o.x_um), from_micro(o.z_um), from_micro(o.heading_urad)};
}

vision::StereoFrame SimRobot::capture() {
  Impl& s = *impl_;
  const std::uint32_t before = s.latest_capture ? s.latest_capture->frame_counter : 0;
  s.emu.hal().trigger_camera();
  const double t = now_s();
  // The exposure: the true head angles and vehicle pose now.
  world::RigJoints q;
  q.pan_rad = s.true_joint(0);
  q.elevation_rad = s.true_joint(1);
  q.vergence_left_rad = s.true_joint(2);
  q.vergence_right_rad = s.true_joint(3);
  const auto& vp = s.emu.plant().vehicle().pose();
  const world::GroundPose robot{vp.x_m, vp.z_m, vp.heading_rad};
  const Eigen::Isometry3d robot_in_world = robot.transform();
  s.left_in_world = robot_in_world * s.rig.left_in_robot(q);
  vision::StereoFrame f;
  f.left = s.renderer.render(s.left_in_world, s.rig.left, t);
  s.left_depth = s.renderer.last_depth().clone();
  f.right = s.renderer.render(robot_in_world * s.rig.right_in_robot(q), s.rig.right, t);
  f.time_s = t;
  // The firmware latches the encoder positions at the edge; the host pairs them by counter.
  for (int i = 0; i < 50; ++i) {
    if (s.latest_capture && s.latest_capture->frame_counter != before) break;
    s.advance_us(kPumpEveryUs);
  }
  if (!s.latest_capture || s.latest_capture->frame_counter == before)
    throw SimError{"the emulated head controller sent no CaptureEvent for a trigger edge"};
  const auto& p = s.latest_capture->position;
  f.joints = {from_micro(p[0]), from_micro(p[1]), from_micro(p[2]), from_micro(p[3])};
  f.joints_latched = true;
  return f;
}

std::optional<common::GroundPose> SimRobot::true_pose() const {
  const auto& vp = impl_->emu.plant().vehicle().pose();
  return common::GroundPose{vp.x_m, vp.z_m, vp.heading_rad};
}

std::optional<Eigen::Vector3d> SimRobot::true_point_at_left(const Eigen::Vector2d& px) const {
  const Impl& s = *impl_;
  if (s.left_depth.empty()) return std::nullopt;
  const int u = static_cast<int>(std::lround(px.x()));
  const int v = static_cast<int>(std::lround(px.y()));
  if (u < 0 || v < 0 || u >= s.left_depth.cols || v >= s.left_depth.rows) return std::nullopt;
  const double depth = static_cast<double>(s.left_depth.at<float>(v, u));
  if (!std::isfinite(depth)) return std::nullopt;
  const auto& in = s.rig.left;
  const cv::Matx33d k{in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1};
  const cv::Vec4d d{in.k1, in.k2, 0, 0};
  std::vector<cv::Point2d> src{{px.x(), px.y()}}, dst;
  cv::undistortPoints(src, dst, k, d);
  const Eigen::Vector3d cam{dst[0].x * depth, dst[0].y * depth, depth};
  return s.left_in_world * cam;
}

std::optional<cv::Mat> SimRobot::surveyed_left_image(const common::GroundPose& from,
                                                     const common::HeadAngles& q) {
  Impl& s = *impl_;
  world::RigJoints j;
  j.pan_rad = q.pan_rad;
  j.elevation_rad = q.elevation_rad;
  j.vergence_left_rad = q.vergence_left_rad;
  j.vergence_right_rad = q.vergence_right_rad;
  const world::GroundPose robot{from.x_m, from.z_m, from.phi_rad};
  return s.renderer.render(robot.transform() * s.rig.left_in_robot(j), s.rig.left, now_s()).clone();
}

std::string SimRobot::describe() const {
  return "simulated robot: firmware core + plant in lockstep, world '" + impl_->scene.name + "'";
}

const world::Scene& SimRobot::scene() const {
  return impl_->scene;
}
std::uint64_t SimRobot::telemetry_lost() const {
  return impl_->lost;
}

}  // namespace vergence::sim
