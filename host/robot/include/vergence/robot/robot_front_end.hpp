// active::FrontEnd over a RobotPort (the simulation or a real robot) and host/vision: the head
// commands and telemetry through the port, the firmware's own trajectory planner for saccade
// durations (with the node's limits), and the cameras' frames searched, acquired and learnt
// with host/vision's front end. The features' appearance (patches) lives here, by id.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "vergence/active/front_end.hpp"
#include "vergence/robot/robot_port.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/vision/head.hpp"
#include "vergence/vision/measurement.hpp"

namespace vergence::robot {

class RobotFrontEnd : public active::FrontEnd {
 public:
  // Reads the head's limits from the robot once (its parameters).
  RobotFrontEnd(RobotPort& robot, const vision::HeadModel& head);

  // Every captured frame's camera_info goes onto the bus too, for the sinks that want it (the
  // calibration this front end reads the images with; the images and the joints are the robot's,
  // published by a PortRecorder between the front end and the robot).
  void publish_to(topics::Bus* bus) { bus_ = bus; }
  // Where the notes of the front end go ("saccade refused at t = 1.20 s: ..."): the run's
  // console. Unset: a line "run: NOTE" on stderr.
  void notes_to(std::function<void(const std::string&)> notes) { notes_ = std::move(notes); }

  double now_s() const override { return robot_.now_s(); }
  void wait_until(double t_s) override { robot_.wait_until(t_s); }
  void stop() override { robot_.stop(); }
  common::GroundPose odometry() const override;
  common::HeadAngles head_angles() const override;
  common::HeadAngles fixation_of(const slam::Vec3& point_in_robot) const override;
  double saccade_duration(const common::HeadAngles& from,
                          const common::HeadAngles& to) const override;
  // Refusals are noted (notes_to) and answered nullopt; EmergencyStop, LinkLost and HeadFaulted
  // pass.
  std::optional<double> saccade(const common::HeadAngles& target) override;
  void capture() override;
  std::optional<slam::Vec3> measure(slam::FeatureId id, const slam::Vec3& h,
                                    const slam::Mat3& S) override;
  std::optional<active::Acquisition> acquire(
      double region_fraction, const std::function<void(const common::HeadAngles&)>& look) override;
  void adopt(slam::FeatureId id) override;
  bool learn_appearance(slam::FeatureId id, const slam::PoseVector& pose,
                        const slam::Vec3& point_in_robot, bool known) override;
  void forget(slam::FeatureId id) override { patches_.erase(id); }

  // The joint angles of the last captured frame (for the head's links in /tf).
  const common::HeadAngles& last_joints() const { return last_.joints; }

 private:
  // One search of `measure` as /slam/search reports it.
  topics::FeatureSearch search_message(slam::FeatureId id, const vision::StereoEllipses& ellipses,
                                       const vision::FeatureMeasurement& m) const;

  RobotPort& robot_;
  const vision::HeadModel& head_;
  HeadLimits limits_;
  vision::FrontEndOptions frontend_;
  vision::StereoFrame last_;
  cv::Mat acquired_;  // the last acquisition's patch, until adopted
  std::map<slam::FeatureId, cv::Mat> patches_;
  topics::Bus* bus_ = nullptr;
  std::function<void(const std::string&)> notes_;
};

// The head's links at joint angles q as /tf transforms, REP-103/105: base_link → head_pan_link
// → head_elevation_link → left_vergence_link, right_vergence_link → each camera's optical frame
// (names.hpp), from the host's head model (vision::head_link_poses).
std::vector<topics::TransformStamped> head_transforms(const vision::HeadGeometry& head,
                                                      const common::HeadAngles& q,
                                                      const topics::Time& stamp);

// A camera's calibration as sensor_msgs/CameraInfo: K, identity R, P = [K | 0], "plumb_bob"
// (k1 k2 p1 p2 k3) or "rational_polynomial" when k4..k6 are used.
topics::CameraInfo camera_info(const vision::CameraModel& camera);

// An 8-bit image (1 or 3 channels, BGR) as sensor_msgs/Image ("mono8", "bgr8"): a copy of its
// pixels that the sinks share. Throws std::invalid_argument for another type.
topics::Image image_message(const cv::Mat& image);
// And back: a sensor_msgs/Image of "mono8" or "bgr8" as a cv::Mat of its own pixels (a copy: a
// recorded message's bytes are not the Mat's to keep). Throws std::invalid_argument naming the
// encoding and size for another encoding, or for data shorter than step × height.
cv::Mat image_mat(const topics::Image& m);

}  // namespace vergence::robot
