#include "vergence/robot/robot_front_end.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdio>
#include <stdexcept>

#include "vergence/fw/trajectory.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/patch.hpp"

namespace vergence::robot {

topics::CameraInfo camera_info(const vision::CameraModel& c) {
  topics::CameraInfo m;
  m.width = static_cast<std::uint32_t>(c.width_px);
  m.height = static_cast<std::uint32_t>(c.height_px);
  const bool rational = c.distortion[5] != 0.0 || c.distortion[6] != 0.0 || c.distortion[7] != 0.0;
  m.distortion_model = rational ? "rational_polynomial" : "plumb_bob";
  m.d.assign(c.distortion.begin(), c.distortion.begin() + (rational ? 8 : 5));
  m.k = {c.fx_px, 0.0, c.cx_px, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 1.0};
  m.r = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  m.p = {c.fx_px, 0.0, c.cx_px, 0.0, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0};
  return m;
}

topics::Image image_message(const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw std::invalid_argument{"image_message: an 8-bit image of 1 or 3 channels is needed"};
  topics::Image m;
  m.width = static_cast<std::uint32_t>(image.cols);
  m.height = static_cast<std::uint32_t>(image.rows);
  m.encoding = image.channels() == 1 ? "mono8" : "bgr8";
  m.step = static_cast<std::uint32_t>(image.cols * image.channels());
  auto pixels = std::make_shared<const cv::Mat>(image.clone());  // continuous, and ours
  m.data.data = pixels->data;
  m.data.size = pixels->total() * pixels->elemSize();
  m.data.owner = std::move(pixels);
  return m;
}

cv::Mat image_mat(const topics::Image& m) {
  const int type = m.encoding == "mono8" ? CV_8UC1 : m.encoding == "bgr8" ? CV_8UC3 : -1;
  const std::size_t channels = type == CV_8UC1 ? 1U : 3U;
  if (type < 0 || m.width == 0 || m.height == 0 || m.step < m.width * channels ||
      m.data.size < static_cast<std::size_t>(m.step) * m.height || m.data.data == nullptr)
    throw std::invalid_argument("an image that is not mono8/bgr8 of its stated size (" +
                                m.encoding + ", " + std::to_string(m.width) + "x" +
                                std::to_string(m.height) + ", " + std::to_string(m.data.size) +
                                " bytes)");
  const cv::Mat view(static_cast<int>(m.height), static_cast<int>(m.width), type,
                     const_cast<std::uint8_t*>(m.data.data), m.step);
  return view.clone();
}

RobotFrontEnd::RobotFrontEnd(RobotPort& robot, const vision::HeadModel& head)
    : robot_(robot), head_(head), limits_(robot.head_limits()) {}

void RobotFrontEnd::capture() {
  last_ = robot_.capture();
  if (bus_ == nullptr) return;
  // The frame's pixels and joints are the robot's (PortRecorder publishes them); the
  // calibration they are read with is what this front end knows.
  namespace topic = topics::topic;
  namespace frame = topics::frame;
  const topics::Time stamp = topics::Time::from_seconds(robot_.now_s());
  const auto info = [&](std::string_view info_topic, std::string_view optical, const cv::Mat& image,
                        const vision::CameraModel& model) {
    if (image.empty() || !bus_->wanted(info_topic)) return;
    topics::CameraInfo m = camera_info(model);
    m.header = {stamp, std::string{optical}};
    bus_->publish(info_topic, std::move(m));
  };
  info(topic::kLeftInfo, frame::kLeftCameraOptical, last_.left, head_.left);
  info(topic::kRightInfo, frame::kRightCameraOptical, last_.right, head_.right);
}

common::GroundPose RobotFrontEnd::odometry() const {
  return robot_.odometry();
}

common::HeadAngles RobotFrontEnd::head_angles() const {
  return robot_.head_angles();
}

common::HeadAngles RobotFrontEnd::fixation_of(const slam::Vec3& point_in_robot) const {
  return vision::fixate(head_.geometry, point_in_robot);
}

double RobotFrontEnd::saccade_duration(const common::HeadAngles& from,
                                       const common::HeadAngles& to) const {
  const std::array<double, 4> a{from.pan_rad, from.elevation_rad, from.vergence_left_rad,
                                from.vergence_right_rad};
  const std::array<double, 4> b{to.pan_rad, to.elevation_rad, to.vergence_left_rad,
                                to.vergence_right_rad};
  const auto lim = [](const AxisLimits& l) {
    return fw::MotionLimits{l.max_velocity_rad_s, l.max_accel_rad_s2};
  };
  const std::array<fw::MotionLimits, 4> limits{lim(limits_.pan), lim(limits_.elevation),
                                               lim(limits_.vergence), lim(limits_.vergence)};
  const auto d = fw::saccade_duration_s(a, b, limits, limits_.servo_rate_hz);
  return d.ok() ? *d.value : 1.0;
}

std::optional<double> RobotFrontEnd::saccade(const common::HeadAngles& target) {
  try {
    return robot_.saccade(target);
  } catch (const EmergencyStop&) {
    throw;  // ends the run
  } catch (const LinkLost&) {
    throw;  // ends the run
  } catch (const HeadFaulted&) {
    throw;  // ends the run
  } catch (const std::exception& e) {
    char when[32];
    std::snprintf(when, sizeof when, "%.2f", robot_.now_s());
    const std::string note = std::string{"saccade refused at t = "} + when + " s: " + e.what();
    if (notes_)
      notes_(note);
    else
      std::fprintf(stderr, "run: %s\n", note.c_str());
    return std::nullopt;  // outside the soft limits: not fixated now
  }
}

std::vector<topics::TransformStamped> head_transforms(const vision::HeadGeometry& head,
                                                      const common::HeadAngles& q,
                                                      const topics::Time& stamp) {
  // REP-103 axes (x forward, y left, z up) in the robot frame's (x left, y up, z forward).
  Eigen::Matrix3d axes;
  axes << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const auto rep = [&axes](const Eigen::Isometry3d& pose) {
    Eigen::Isometry3d out = pose;
    out.linear() = pose.linear() * axes;
    return out;
  };
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = axes;
  const vision::HeadLinkPoses l = vision::head_link_poses(head, q);
  const Eigen::Isometry3d pan = rep(l.pan);
  const Eigen::Isometry3d elevation = rep(l.elevation);
  const Eigen::Isometry3d left = rep(l.left_vergence);
  const Eigen::Isometry3d right = rep(l.right_vergence);
  const auto tf = [&stamp](std::string_view parent, std::string_view child,
                           const Eigen::Isometry3d& parent_pose,
                           const Eigen::Isometry3d& child_pose) {
    const Eigen::Isometry3d t = parent_pose.inverse() * child_pose;
    const Eigen::Quaterniond r{t.linear()};
    topics::TransformStamped m;
    m.header = {stamp, std::string{parent}};
    m.child_frame_id = std::string{child};
    m.transform.translation = {t.translation().x(), t.translation().y(), t.translation().z()};
    m.transform.rotation = {r.x(), r.y(), r.z(), r.w()};
    return m;
  };
  namespace frame = topics::frame;
  return {tf(frame::kBaseLink, frame::kHeadPan, base, pan),
          tf(frame::kHeadPan, frame::kHeadElevation, pan, elevation),
          tf(frame::kHeadElevation, frame::kLeftVergence, elevation, left),
          tf(frame::kHeadElevation, frame::kRightVergence, elevation, right),
          tf(frame::kLeftVergence, frame::kLeftCameraOptical, left, l.left_camera),
          tf(frame::kRightVergence, frame::kRightCameraOptical, right, l.right_camera)};
}

topics::FeatureSearch RobotFrontEnd::search_message(slam::FeatureId id,
                                                    const vision::StereoEllipses& ellipses,
                                                    const vision::FeatureMeasurement& m) const {
  const auto ellipse = [](const vision::ImageEllipse& e) {
    return topics::ImageEllipse{e.centre_px.x(), e.centre_px.y(), e.covariance_px2(0, 0),
                                e.covariance_px2(0, 1), e.covariance_px2(1, 1)};
  };
  topics::FeatureSearch s;
  s.header = {topics::Time::from_seconds(std::max(0.0, last_.time_s)),
              std::string{topics::frame::kLeftCameraOptical}};
  s.feature_id = static_cast<std::uint32_t>(id);
  s.n_sigma = frontend_.patch.n_sigma;
  s.left = ellipse(ellipses.left);
  s.right = ellipse(ellipses.right);
  s.found = m.ok();
  s.failure = m.ok() ? "" : vision::to_string(m.failure);
  s.left_matched = m.left.ok();
  s.right_matched = m.right.ok();
  if (s.left_matched) {
    s.left_match_u_px = m.left.position_px.x();
    s.left_match_v_px = m.left.position_px.y();
  }
  if (s.right_matched) {
    s.right_match_u_px = m.right.position_px.x();
    s.right_match_v_px = m.right.position_px.y();
  }
  return s;
}

std::optional<slam::Vec3> RobotFrontEnd::measure(slam::FeatureId id, const slam::Vec3& h,
                                                 const slam::Mat3& S) {
  const vision::IdealAngles predicted{h[0], h[1], h[2]};
  const auto ellipses = vision::project_innovation(head_, last_.joints, predicted, S);
  if (!ellipses) return std::nullopt;
  const vision::FeatureMeasurement m =
      vision::measure_feature(head_, last_, patches_.at(id), *ellipses, frontend_);
  if (bus_ != nullptr && bus_->wanted(topics::topic::kSlamSearch))
    bus_->publish(topics::topic::kSlamSearch, search_message(id, *ellipses, m));
  if (!m.ok()) return std::nullopt;
  return m.measurement.angles.vector();
}

std::optional<active::Acquisition> RobotFrontEnd::acquire(
    double region_fraction, const std::function<void(const common::HeadAngles&)>& look) {
  acquired_ = cv::Mat{};
  // Its own copy: `look` captures into last_ while acquire_feature still reads the first frame.
  const vision::StereoFrame first = last_;
  const cv::Rect region = vision::central_region(first.left.size(), region_fraction);
  const vision::AcquireResult a = vision::acquire_feature(
      head_, first, region,
      [&](const common::HeadAngles& next) {
        look(next);
        return last_;
      },
      frontend_);
  if (!a.ok()) return std::nullopt;
  acquired_ = a.feature.patch;
  active::Acquisition out;
  out.angles = a.feature.measurement.angles.vector();
  out.truth = robot_.true_point_at_left({head_.left.cx_px, head_.left.cy_px});
  return out;
}

void RobotFrontEnd::adopt(slam::FeatureId id) {
  patches_[id] = acquired_;
  acquired_ = cv::Mat{};
}

// A patch cut from the robot's own frame is centred where the estimated pose projects the
// stated point, which is beside it by the robot's error at that instant (1-2 cm): a known
// landmark's zero covariance is right only for a patch surveyed at the stated point itself.
// Its survey is taken from the estimated pose with the same head angles, so the point projects
// where the patch is cut.
bool RobotFrontEnd::learn_appearance(slam::FeatureId id, const slam::PoseVector& pose,
                                     const slam::Vec3& point_in_robot, bool known) {
  const auto proj = vision::project(head_, last_.joints, point_in_robot);
  cv::Mat image = last_.left;
  if (known)
    if (auto survey = robot_.surveyed_left_image({pose[0], pose[1], pose[2]}, last_.joints))
      image = *survey;
  cv::Mat patch;
  if (proj.left) patch = vision::extract_patch(image, *proj.left, frontend_.patch.patch_size_px);
  if (patch.empty()) return false;
  patches_[id] = patch;
  return true;
}

}  // namespace vergence::robot
