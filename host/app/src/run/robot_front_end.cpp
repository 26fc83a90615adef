#include "vergence/app/run/robot_front_end.hpp"

#include <array>

#include "vergence/app/console.hpp"
#include "vergence/fw/trajectory.hpp"
#include "vergence/vision/patch.hpp"

namespace vergence::app {

RobotFrontEnd::RobotFrontEnd(RobotPort& robot, const vision::HeadModel& head)
    : robot_(robot), head_(head), limits_(robot.head_limits()) {}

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
    Console::err().message("run: saccade refused at t = %.2f s: %s", robot_.now_s(), e.what());
    return std::nullopt;  // outside the soft limits: not fixated now
  }
}

std::optional<slam::Vec3> RobotFrontEnd::measure(slam::FeatureId id, const slam::Vec3& h,
                                                 const slam::Mat3& S) {
  const vision::IdealAngles predicted{h[0], h[1], h[2]};
  const auto ellipses = vision::project_innovation(head_, last_.joints, predicted, S);
  if (!ellipses) return std::nullopt;
  const vision::FeatureMeasurement m =
      vision::measure_feature(head_, last_, patches_.at(id), *ellipses, frontend_);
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

}  // namespace vergence::app
