// Topic names and frame ids of the typed stream (docs/topics.md). Topics follow ROS 2's naming
// (absolute, lower_snake_case); the recorder, the live server and the ROS 2 publisher use them
// as they are. Frames follow REP-105 (map → odom → base_link) and REP-103 (x forward, y left,
// z up), plus the paper's world frame W for Vergence's own messages.
#pragma once

#include <array>
#include <string_view>

namespace vergence::topics {

namespace topic {
// The run.
inline constexpr std::string_view kRunInfo = "/run/info";        // RunInfo
inline constexpr std::string_view kRunSummary = "/run/summary";  // RunSummary
inline constexpr std::string_view kLog = "/rosout";              // Log
// The active-vision filter.
inline constexpr std::string_view kSlamStep = "/slam/step";            // ActiveStep
inline constexpr std::string_view kSlamFeatures = "/slam/features";    // FeatureMap
inline constexpr std::string_view kSlamPose = "/slam/pose";            // PoseWithCovarianceStamped
inline constexpr std::string_view kSlamLandmarks = "/slam/landmarks";  // MarkerArray
inline constexpr std::string_view kSlamSearch = "/slam/search";        // FeatureSearch
// The robot.
inline constexpr std::string_view kTf = "/tf";  // TFMessage
// Transforms that never change (the grid vehicles' laser mounts), once at the start.
inline constexpr std::string_view kTfStatic = "/tf_static";                  // TFMessage
inline constexpr std::string_view kOdom = "/odom";                           // Odometry
inline constexpr std::string_view kJointStates = "/joint_states";            // JointState
inline constexpr std::string_view kLeftImage = "/camera/left/image_raw";     // Image
inline constexpr std::string_view kRightImage = "/camera/right/image_raw";   // Image
inline constexpr std::string_view kLeftInfo = "/camera/left/camera_info";    // CameraInfo
inline constexpr std::string_view kRightInfo = "/camera/right/camera_info";  // CameraInfo
inline constexpr std::string_view kRobotPort = "/robot/port";                // PortCall
inline constexpr std::string_view kSurveyImage = "/robot/survey_image";      // Image
// The link to the head controller: every headlink frame, both ways.
inline constexpr std::string_view kHeadlinkFrames = "/headlink/frames";  // HeadlinkFrame
// The head controller's mode, faults, axes and link, from those frames.
inline constexpr std::string_view kHeadStatus = "/head/status";  // HeadStatus

// Every topic of `vergence run` (docs/topics.md has a row for each; a test checks it).
inline constexpr std::array kAll{kRunInfo,      kRunSummary,     kLog,           kSlamStep,
                                 kSlamFeatures, kSlamPose,       kSlamLandmarks, kSlamSearch,
                                 kTf,           kOdom,           kJointStates,   kLeftImage,
                                 kRightImage,   kLeftInfo,       kRightInfo,     kRobotPort,
                                 kSurveyImage,  kHeadlinkFrames, kHeadStatus};
}  // namespace topic

namespace frame {
inline constexpr std::string_view kWorld = "world";  // the paper's W: x left, y up, z forward
inline constexpr std::string_view kMap = "map";
inline constexpr std::string_view kOdom = "odom";
inline constexpr std::string_view kBaseLink = "base_link";
inline constexpr std::string_view kLeftCameraOptical = "left_camera_optical_frame";
inline constexpr std::string_view kRightCameraOptical = "right_camera_optical_frame";
// The head's links (REP-103 axes: x forward, y left, z up), base_link → pan → elevation → each
// vergence link → that camera's optical frame (z forward, x right, y down).
inline constexpr std::string_view kHeadPan = "head_pan_link";
inline constexpr std::string_view kHeadElevation = "head_elevation_link";
inline constexpr std::string_view kLeftVergence = "left_vergence_link";
inline constexpr std::string_view kRightVergence = "right_vergence_link";
}  // namespace frame

}  // namespace vergence::topics
