// The robot port's log and its replay (port_log.hpp).
#include "vergence/robot/port_log.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "vergence/fw/trajectory.hpp"
#include "vergence/robot/robot_front_end.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::robot {
namespace {

using topics::PortCall;
namespace topic = topics::topic;

const char* call_name(std::uint8_t kind) {
  switch (kind) {
    case PortCall::kNow:
      return "now_s";
    case PortCall::kWaitUntil:
      return "wait_until";
    case PortCall::kHeadLimits:
      return "head_limits";
    case PortCall::kSaccade:
      return "saccade";
    case PortCall::kHeadAngles:
      return "head_angles";
    case PortCall::kWheelbase:
      return "wheelbase_m";
    case PortCall::kDrive:
      return "drive";
    case PortCall::kStop:
      return "stop";
    case PortCall::kOdometry:
      return "odometry";
    case PortCall::kCapture:
      return "capture";
    case PortCall::kTruePose:
      return "true_pose";
    case PortCall::kTruePointAtLeft:
      return "true_point_at_left";
    case PortCall::kSurveyedLeftImage:
      return "surveyed_left_image";
    default:
      return "an unknown call";
  }
}

std::vector<double> angles(const common::HeadAngles& q) {
  return {q.pan_rad, q.elevation_rad, q.vergence_left_rad, q.vergence_right_rad};
}

std::vector<double> pose(const common::GroundPose& p) {
  return {p.x_m, p.z_m, p.phi_rad};
}

// A recorded result, checked for its size (a recording is untrusted input).
const std::vector<double>& result_of(const PortCall& c, std::size_t n) {
  if (c.result.size() != n)
    throw std::runtime_error("the recording's robot call " + std::to_string(c.seq) + " (" +
                             call_name(c.call) + ") has " + std::to_string(c.result.size()) +
                             " numbers where " + std::to_string(n) + " belong");
  return c.result;
}

common::HeadAngles angles_of(const std::vector<double>& r, std::size_t at) {
  return {r[at], r[at + 1], r[at + 2], r[at + 3]};
}

}  // namespace

// --- PortRecorder -------------------------------------------------------------------------

PortRecorder::PortRecorder(RobotPort& robot, topics::Bus& bus) : robot_(robot), bus_(bus) {}

void PortRecorder::publish(PortCall&& m) const {
  // Stamped with the robot's time as the pipeline last learnt it, not by asking the robot again:
  // a question of the recorder's own would be one more call for a replayed robot to answer.
  if (m.call == PortCall::kNow && m.result.size() == 1) known_t_ = std::max(known_t_, m.result[0]);
  if (m.call == PortCall::kWaitUntil && m.args.size() == 1)
    known_t_ = std::max(known_t_, m.args[0]);
  m.seq = seq_++;
  m.header.stamp = topics::Time::from_seconds(known_t_);
  bus_.publish(topic::kRobotPort, std::move(m));
}

template <class F, class A>
auto PortRecorder::record(std::uint8_t kind, std::vector<double> args, F&& call, A&& answer) const
    -> decltype(call()) {
  if (!bus_.wanted(topic::kRobotPort)) return call();
  PortCall m;
  m.call = kind;
  m.args = std::move(args);
  const auto failed = [&](std::uint8_t outcome, const std::exception& e,
                          std::vector<double> error_args) {
    m.outcome = outcome;
    m.text = e.what();
    m.error_args = std::move(error_args);
    publish(std::move(m));
  };
  try {
    if constexpr (std::is_void_v<decltype(call())>) {
      call();
      answer(m.result);
      publish(std::move(m));
    } else {
      auto value = call();
      answer(m.result, value);
      publish(std::move(m));
      return value;
    }
  } catch (const EmergencyStop& e) {
    failed(PortCall::kEmergencyStop, e, {});
    throw;
  } catch (const CamerasEnded& e) {
    failed(PortCall::kCamerasEnded, e, {});
    throw;
  } catch (const LinkLost& e) {
    failed(PortCall::kLinkLost, e, {e.at_s(), e.silent_s()});
    throw;
  } catch (const HeadFaulted& e) {
    failed(PortCall::kHeadFaulted, e, {e.at_s()});
    throw;
  } catch (const std::exception& e) {
    failed(PortCall::kOtherError, e, {});
    throw;
  }
}

double PortRecorder::now_s() const {
  return record(
      PortCall::kNow, {}, [&] { return robot_.now_s(); },
      [](std::vector<double>& r, double t) { r = {t}; });
}

void PortRecorder::wait_until(double t_s) {
  record(
      PortCall::kWaitUntil, {t_s}, [&] { robot_.wait_until(t_s); }, [](std::vector<double>&) {});
}

HeadLimits PortRecorder::head_limits() {
  return record(
      PortCall::kHeadLimits, {}, [&] { return robot_.head_limits(); },
      [](std::vector<double>& r, const HeadLimits& h) {
        r = {h.pan.max_velocity_rad_s,
             h.pan.max_accel_rad_s2,
             h.elevation.max_velocity_rad_s,
             h.elevation.max_accel_rad_s2,
             h.vergence.max_velocity_rad_s,
             h.vergence.max_accel_rad_s2,
             h.servo_rate_hz};
      });
}

double PortRecorder::saccade(const common::HeadAngles& target) {
  return record(
      PortCall::kSaccade, angles(target), [&] { return robot_.saccade(target); },
      [](std::vector<double>& r, double d) { r = {d}; });
}

common::HeadAngles PortRecorder::head_angles() const {
  return record(
      PortCall::kHeadAngles, {}, [&] { return robot_.head_angles(); },
      [](std::vector<double>& r, const common::HeadAngles& q) { r = angles(q); });
}

double PortRecorder::wheelbase_m() {
  return record(
      PortCall::kWheelbase, {}, [&] { return robot_.wheelbase_m(); },
      [](std::vector<double>& r, double l) { r = {l}; });
}

void PortRecorder::drive(double steering_rad, double speed_mps) {
  record(
      PortCall::kDrive, {steering_rad, speed_mps}, [&] { robot_.drive(steering_rad, speed_mps); },
      [](std::vector<double>&) {});
}

void PortRecorder::stop() {
  record(
      PortCall::kStop, {}, [&] { robot_.stop(); }, [](std::vector<double>&) {});
}

common::GroundPose PortRecorder::odometry() const {
  return record(
      PortCall::kOdometry, {}, [&] { return robot_.odometry(); },
      [](std::vector<double>& r, const common::GroundPose& p) { r = pose(p); });
}

vision::StereoFrame PortRecorder::capture() {
  vision::StereoFrame f = record(
      PortCall::kCapture, {}, [&] { return robot_.capture(); },
      [](std::vector<double>& r, const vision::StereoFrame& s) {
        r = {s.time_s,
             s.joints.pan_rad,
             s.joints.elevation_rad,
             s.joints.vergence_left_rad,
             s.joints.vergence_right_rad,
             s.joints_latched ? 1.0 : 0.0,
             s.left.empty() ? 0.0 : 1.0,
             s.right.empty() ? 0.0 : 1.0};
      });
  // The frame itself: its pixels and the head's angles, stamped with the exposure.
  const topics::Time stamp = topics::Time::from_seconds(f.time_s);
  if (bus_.wanted(topic::kJointStates)) {
    topics::JointState j;
    j.header.stamp = stamp;
    j.name = {"head_pan", "head_elevation", "head_vergence_left", "head_vergence_right"};
    j.position = angles(f.joints);
    bus_.publish(topic::kJointStates, std::move(j));
  }
  const auto image = [&](std::string_view t, std::string_view frame, const cv::Mat& m) {
    if (m.empty() || !bus_.wanted(t)) return;
    topics::Image msg = image_message(m);
    msg.header = {stamp, std::string{frame}};
    bus_.publish(t, std::move(msg));
  };
  image(topic::kLeftImage, topics::frame::kLeftCameraOptical, f.left);
  image(topic::kRightImage, topics::frame::kRightCameraOptical, f.right);
  return f;
}

std::optional<common::GroundPose> PortRecorder::true_pose() const {
  return record(
      PortCall::kTruePose, {}, [&] { return robot_.true_pose(); },
      [](std::vector<double>& r, const std::optional<common::GroundPose>& p) {
        if (p) r = pose(*p);
      });
}

std::optional<Eigen::Vector3d> PortRecorder::true_point_at_left(const Eigen::Vector2d& px) const {
  return record(
      PortCall::kTruePointAtLeft, {px.x(), px.y()}, [&] { return robot_.true_point_at_left(px); },
      [](std::vector<double>& r, const std::optional<Eigen::Vector3d>& p) {
        if (p) r = {p->x(), p->y(), p->z()};
      });
}

std::optional<cv::Mat> PortRecorder::surveyed_left_image(const common::GroundPose& from,
                                                         const common::HeadAngles& q) {
  std::vector<double> args = pose(from);
  for (const double a : angles(q))
    args.push_back(a);
  std::optional<cv::Mat> survey = record(
      PortCall::kSurveyedLeftImage, std::move(args),
      [&] { return robot_.surveyed_left_image(from, q); },
      [](std::vector<double>& r, const std::optional<cv::Mat>& m) {
        if (m && !m->empty()) r = {1.0};
      });
  if (survey && !survey->empty() && bus_.wanted(topic::kSurveyImage)) {
    topics::Image msg = image_message(*survey);
    msg.header = {topics::Time::from_seconds(known_t_),
                  std::string{topics::frame::kLeftCameraOptical}};
    bus_.publish(topic::kSurveyImage, std::move(msg));
  }
  return survey;
}

std::string PortRecorder::describe() const {
  return robot_.describe();  // not a run's input: the CLI asks it outside the run as well
}

// --- PortLog ------------------------------------------------------------------------------

void PortLog::add(const topics::Message& m) {
  if (m.topic == topic::kRobotPort) {
    if (const auto* c = m.get<PortCall>()) calls.push_back(*c);
  } else if (const auto* image = m.get<topics::Image>()) {
    if (m.topic == topic::kLeftImage) left.push_back(image_mat(*image));
    if (m.topic == topic::kRightImage) right.push_back(image_mat(*image));
    if (m.topic == topic::kSurveyImage) surveys.push_back(image_mat(*image));
  }
}

bool PortLogCollector::wants(std::string_view t) const {
  return t == topic::kRobotPort || t == topic::kLeftImage || t == topic::kRightImage ||
         t == topic::kSurveyImage;
}

void PortLogCollector::receive(const topics::Message& m) {
  const std::lock_guard lock{mutex_};
  log_.add(m);
}

PortLog PortLogCollector::take() {
  const std::lock_guard lock{mutex_};
  return std::exchange(log_, {});
}

// --- ReplayRobot --------------------------------------------------------------------------

ReplayRobot::ReplayRobot(PortLog log, std::function<void(const std::string&)> diverged)
    : log_(std::move(log)), on_diverged_(std::move(diverged)) {
  if (log_.calls.empty())
    throw std::invalid_argument("the recording has no robot calls (/robot/port) to replay");
  // Where each capture's images are, and each kind's calls in time order.
  std::size_t l = 0, r = 0;
  images_.assign(log_.calls.size(), {kNone, kNone});
  for (std::size_t i = 0; i < log_.calls.size(); ++i) {
    const PortCall& c = log_.calls[i];
    if (c.outcome != PortCall::kReturned) continue;
    by_kind_[c.call].push_back(i);
    if (c.call == PortCall::kHeadLimits && !limits_) {
      const auto& v = result_of(c, 7);
      limits_ = HeadLimits{{v[0], v[1]}, {v[2], v[3]}, {v[4], v[5]}, v[6]};
    }
    if (c.call == PortCall::kCapture) {
      const auto& v = result_of(c, 8);
      if (v[6] != 0.0) images_[i].first = l++;
      if (v[7] != 0.0) images_[i].second = r++;
    }
  }
  if (l > log_.left.size() || r > log_.right.size())
    throw std::invalid_argument("the recording has " + std::to_string(log_.left.size()) +
                                " left and " + std::to_string(log_.right.size()) +
                                " right images for captures that had " + std::to_string(l) +
                                " and " + std::to_string(r));
}

void ReplayRobot::diverge(const std::string& why) const {
  if (diverged_) return;
  diverged_ = true;
  if (on_diverged_)
    on_diverged_("the replay left the recording at robot call " + std::to_string(next_) + ": " +
                 why + "; from here on the recording answers by time");
}

const PortCall* ReplayRobot::next(std::uint8_t kind, const std::vector<double>& args) const {
  if (diverged_) return nullptr;
  if (next_ >= log_.calls.size()) {
    diverge(std::string{"the recording ends, the pipeline asks "} + call_name(kind));
    return nullptr;
  }
  const PortCall& c = log_.calls[next_];
  if (c.call != kind || c.args != args) {
    diverge(std::string{"the pipeline asks "} + call_name(kind) +
            (c.call == kind ? " with other arguments" : "") + " where the recording has " +
            call_name(c.call));
    return nullptr;
  }
  ++next_;
  t_ = std::max(t_, c.header.stamp.seconds());
  switch (c.outcome) {
    case PortCall::kReturned:
      return &c;
    case PortCall::kEmergencyStop:
      throw EmergencyStop{c.text};
    case PortCall::kCamerasEnded:
      throw CamerasEnded{c.text};
    case PortCall::kLinkLost:
      if (c.error_args.size() != 2) break;
      throw LinkLost{c.text, c.error_args[0], c.error_args[1]};
    case PortCall::kHeadFaulted:
      if (c.error_args.size() != 1) break;
      throw HeadFaulted{c.text, c.error_args[0]};
    default:
      throw std::runtime_error{c.text};
  }
  throw std::runtime_error("the recording's robot call " + std::to_string(c.seq) +
                           " ended with an exception whose numbers are missing");
}

const PortCall* ReplayRobot::at_time(std::uint8_t kind, double t) const {
  const auto it = by_kind_.find(kind);
  if (it == by_kind_.end() || it->second.empty()) return nullptr;
  const std::vector<std::size_t>& v = it->second;
  // The last at or before t; the first if all are later.
  const auto after = std::upper_bound(v.begin(), v.end(), t, [this](double x, std::size_t i) {
    return x < log_.calls[i].header.stamp.seconds();
  });
  return &log_.calls[after == v.begin() ? v.front() : *(after - 1)];
}

double ReplayRobot::now_s() const {
  if (const PortCall* c = next(PortCall::kNow, {})) t_ = result_of(*c, 1)[0];
  return t_;
}

void ReplayRobot::wait_until(double t_s) {
  (void)next(PortCall::kWaitUntil, {t_s});
  t_ = std::max(t_, t_s);
  if (on_wait_) on_wait_(t_);
}

HeadLimits ReplayRobot::head_limits() {
  if (const PortCall* c = next(PortCall::kHeadLimits, {})) {
    const auto& r = result_of(*c, 7);
    return {{r[0], r[1]}, {r[2], r[3]}, {r[4], r[5]}, r[6]};
  }
  if (!limits_) throw std::runtime_error("the recording never told the head's limits");
  return *limits_;
}

double ReplayRobot::saccade(const common::HeadAngles& target) {
  if (const PortCall* c = next(PortCall::kSaccade, angles(target))) return result_of(*c, 1)[0];
  // Priced as the head controller's planner would with the recorded limits; it arrives at once
  // (the pipeline waits out the duration).
  if (!limits_) throw std::runtime_error("the recording never told the head's limits");
  const auto lim = [](const AxisLimits& l) {
    return fw::MotionLimits{l.max_velocity_rad_s, l.max_accel_rad_s2};
  };
  const std::array<fw::MotionLimits, 4> limits{lim(limits_->pan), lim(limits_->elevation),
                                               lim(limits_->vergence), lim(limits_->vergence)};
  const std::vector<double> from = angles(head_), to = angles(target);
  const std::array<double, 4> a{from[0], from[1], from[2], from[3]};
  const std::array<double, 4> b{to[0], to[1], to[2], to[3]};
  const auto d = fw::saccade_duration_s(a, b, limits, limits_->servo_rate_hz);
  head_ = target;
  return d.ok() ? *d.value : 1.0;
}

common::HeadAngles ReplayRobot::head_angles() const {
  if (const PortCall* c = next(PortCall::kHeadAngles, {})) return angles_of(result_of(*c, 4), 0);
  return head_;
}

double ReplayRobot::wheelbase_m() {
  if (const PortCall* c = next(PortCall::kWheelbase, {})) return result_of(*c, 1)[0];
  if (const PortCall* c = at_time(PortCall::kWheelbase, t_)) return result_of(*c, 1)[0];
  throw std::runtime_error("the recording never told the base's wheelbase");
}

void ReplayRobot::drive(double steering_rad, double speed_mps) {
  (void)next(PortCall::kDrive, {steering_rad, speed_mps});
}

void ReplayRobot::stop() {
  (void)next(PortCall::kStop, {});
}

common::GroundPose ReplayRobot::odometry() const {
  const PortCall* c = next(PortCall::kOdometry, {});
  if (c == nullptr) c = at_time(PortCall::kOdometry, t_);
  if (c == nullptr) return {};
  const auto& r = result_of(*c, 3);
  return {r[0], r[1], r[2]};
}

vision::StereoFrame ReplayRobot::capture() {
  const PortCall* c = next(PortCall::kCapture, {});
  if (c == nullptr) {
    // By time: the first frame after the last one returned, captured at or after now.
    for (const std::size_t i : by_kind_[PortCall::kCapture]) {
      if (i < capture_from_ || result_of(log_.calls[i], 8)[0] + 1e-9 < t_) continue;
      c = &log_.calls[i];
      break;
    }
    if (c == nullptr)
      throw CamerasEnded{"the recording has no frame after t = " + std::to_string(t_) + " s"};
  }
  const std::size_t index = static_cast<std::size_t>(c - log_.calls.data());
  capture_from_ = index + 1;
  const auto& v = result_of(*c, 8);
  vision::StereoFrame f;
  f.time_s = v[0];
  f.joints = angles_of(v, 1);
  f.joints_latched = v[5] != 0.0;
  if (images_[index].first != kNone) f.left = log_.left[images_[index].first];
  if (images_[index].second != kNone) f.right = log_.right[images_[index].second];
  if (diverged_) {
    head_ = f.joints;
    t_ = std::max(t_, f.time_s);  // a capture waits for its frame
  }
  return f;
}

std::optional<common::GroundPose> ReplayRobot::true_pose() const {
  const PortCall* c = next(PortCall::kTruePose, {});
  if (c == nullptr) c = at_time(PortCall::kTruePose, t_);
  if (c == nullptr || c->result.empty()) return std::nullopt;
  const auto& r = result_of(*c, 3);
  return common::GroundPose{r[0], r[1], r[2]};
}

std::optional<Eigen::Vector3d> ReplayRobot::true_point_at_left(const Eigen::Vector2d& px) const {
  const PortCall* c = next(PortCall::kTruePointAtLeft, {px.x(), px.y()});
  if (c == nullptr || c->result.empty()) return std::nullopt;
  const auto& r = result_of(*c, 3);
  return Eigen::Vector3d{r[0], r[1], r[2]};
}

std::optional<cv::Mat> ReplayRobot::surveyed_left_image(const common::GroundPose& from,
                                                        const common::HeadAngles& q) {
  std::vector<double> args = pose(from);
  for (const double a : angles(q))
    args.push_back(a);
  const PortCall* c = next(PortCall::kSurveyedLeftImage, args);
  if (c == nullptr || c->result.empty()) return std::nullopt;
  if (surveys_used_ >= log_.surveys.size())
    throw std::runtime_error("the recording has fewer survey images than surveys");
  return log_.surveys[surveys_used_++];
}

std::string ReplayRobot::describe() const {
  return "a replay of " + std::to_string(log_.calls.size()) + " recorded robot calls";
}

}  // namespace vergence::robot
