// The messages of Vergence's own that ROS 2 has no type for: the active-vision filter's step,
// its map of features with their covariances and attempt counts, and a run's description and
// summary. Each is a ROS 2 message too (package vergence_msgs, its definition in kRosType's
// name; docs/topics.md lists the fields), built only of ROS's field types, so a recorder or a
// ROS 2 publisher carries it like any other.
//
// Positions here are in the paper's world frame W (x left, y up, z forward) and the robot's pose
// on the ground is (x, z, φ), φ from +z towards +x — the filter's own numbers, exactly, because
// the outputs (metrics.json, the TUM files, map.yaml) are computed from them and must not change
// by a round trip through a quaternion. The ROS-frame views of the same quantities (the pose
// with covariance in `map`, the landmarks as markers) are published beside them (convert.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/topics/ros_messages.hpp"

namespace vergence::topics {

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

// A pose on the ground in W (common::GroundPose as a message). NaN where unknown: the truth of a
// run on a real robot.
struct GroundPose {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/GroundPose";
  double x_m = 0.0;
  double z_m = 0.0;
  double phi_rad = 0.0;
};

inline constexpr GroundPose kUnknownGroundPose{kUnknown, kUnknown, kUnknown};

// Row-major 3×3 over (x, z, φ) of the ground pose, or over (x, y, z) of a feature in W.
using Covariance3 = std::array<double, 9>;

// One step of the active-vision filter (one camera frame interval), topic /slam/step.
struct ActiveStep {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/ActiveStep";
  Header header;  // robot time of the step; frame "world" (W)
  GroundPose estimate;
  Covariance3 pose_covariance{};
  GroundPose truth = kUnknownGroundPose;  // the simulation's; unknown on a real robot
  bool has_fixation = false;              // a feature was fixated (searched for) in this step
  std::uint32_t fixated_id = 0;
  bool measured = false;  // ... and found and used
  std::vector<std::uint32_t> visible_ids;
  std::vector<double> visible_volumes;  // V_S of each visible feature, m³ (same order)
};

struct Feature {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/Feature";
  std::uint32_t id = 0;
  std::string label;               // a landmark's label from the world file; empty otherwise
  std::string kind = "estimated";  // "estimated", "prior" or "known"
  Point position;                  // in W
  Covariance3 covariance{};        // in W
  bool has_truth = false;
  Point truth;  // the world point the feature was initialised on (simulation)
  std::uint32_t attempts = 0;
  std::uint32_t successes = 0;
};

// The map and the robot at a moment, topic /slam/features: published at the start, at the
// scenario's snapshot times, at chosen events ("before re-fixation") and at the end ("end").
struct FeatureMap {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/FeatureMap";
  // The caption of the map published once a second for the live views; the others are the
  // run's snapshots.
  static constexpr std::string_view kLiveCaption = "live";
  Header header;        // frame "world"
  std::string caption;  // "start", "t = 30 s", "end", "live", ...
  GroundPose estimate;
  Covariance3 pose_covariance{};
  GroundPose truth = kUnknownGroundPose;
  std::vector<Feature> features;
};

struct Point2 {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/Point2";
  double x_m = 0.0;
  double z_m = 0.0;
};

struct Segment2 {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/Segment2";
  double x0_m = 0.0, z0_m = 0.0, x1_m = 0.0, z1_m = 0.0;
};

struct NamedPoint2 {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/NamedPoint2";
  std::string label;
  double x_m = 0.0;
  double z_m = 0.0;
};

// One call the pipeline made of its robot (robot::RobotPort) and what the robot answered, topic
// /robot/port, in call order: everything the run learnt from its robot, so that a recording can
// stand in for the robot (robot::ReplayRobot) and a replay with the same code and options makes
// the same calls and gets the same answers. The numbers are the port's own doubles, exactly.
// A capture's pixels are the next /camera/left/image_raw and /camera/right/image_raw; a survey's
// image the next /robot/survey_image.
struct PortCall {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/PortCall";
  // What was called (the RobotPort member of that name).
  static constexpr std::uint8_t kNow = 0, kWaitUntil = 1, kHeadLimits = 2, kSaccade = 3,
                                kHeadAngles = 4, kWheelbase = 5, kDrive = 6, kStop = 7,
                                kOdometry = 8, kCapture = 9, kTruePose = 10, kTruePointAtLeft = 11,
                                kSurveyedLeftImage = 12;
  // How it ended: with its result, or with one of the exceptions that end a run, or another.
  static constexpr std::uint8_t kReturned = 0, kEmergencyStop = 1, kCamerasEnded = 2, kLinkLost = 3,
                                kHeadFaulted = 4, kOtherError = 5;
  Header header;  // the robot's time as the pipeline last learnt it (now_s, wait_until)
  std::uint64_t seq = 0;
  std::uint8_t call = 0;
  std::vector<double> args;
  // now_s: t. head_limits: pan v, a, elevation v, a, vergence v, a, servo rate. saccade: its
  // duration. head_angles, capture's joints: pan, elevation, vergence left, right. odometry,
  // true_pose: x, z, φ. capture: time_s, the four joints, joints_latched (0/1), left and right
  // present (0/1). true_point_at_left: x, y, z. An optional's absence is an empty result.
  std::vector<double> result;
  std::uint8_t outcome = kReturned;
  std::string text;  // the exception's message (describe() is not a run's input: not recorded)
  // LinkLost: at_s, silent_s; HeadFaulted: at_s.
  std::vector<double> error_args;
};

// An ellipse in an image: its centre and its covariance (pixels, pixels²; u right, v down).
struct ImageEllipse {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/ImageEllipse";
  double u_px = 0.0;
  double v_px = 0.0;
  double cov_uu_px2 = 0.0;
  double cov_uv_px2 = 0.0;
  double cov_vv_px2 = 0.0;
};

// One search for the fixated feature in a stereo frame, topic /slam/search (§III-B): the
// innovation covariance S projected into both images as the ellipses searched (n_sigma of
// each covariance), and where the patch was found, if it was.
struct FeatureSearch {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/FeatureSearch";
  Header header;  // the frame's exposure; frame left_camera_optical_frame
  std::uint32_t feature_id = 0;
  double n_sigma = 3.0;
  ImageEllipse left;
  ImageEllipse right;
  bool found = false;
  std::string failure;  // why not found ("left not found", ...); empty when found
  double left_match_u_px = 0.0, left_match_v_px = 0.0;    // when the left match exists
  double right_match_u_px = 0.0, right_match_v_px = 0.0;  // when the right match exists
  bool left_matched = false;
  bool right_matched = false;
};

// --- the cooperative grid vehicles (Li & Nashashibi), under the vehicle's name -----------------
// Poses are the grid library's (X forward, Y left, θ counter-clockwise), as geometry_msgs/Pose2D.

// One laser scan of a vehicle, topic /<name>/step: where it is by its local SLAM and by the GPS
// EKF, and where it truly is.
struct VehicleStep {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/VehicleStep";
  Header header;     // the scan's time; frame "<name>/local_map"
  double t_s = 0.0;  // the same time in seconds, as the vehicle counts it (no rounding to ns)
  Pose2D truth;      // in the global frame (the simulation's ground truth)
  Pose2D local;      // the scan-matched pose in the local map frame
  Pose2D global;     // the GPS EKF's pose in the global frame
};

// One merging period in which the other vehicle was in range, topic /<name>/merge: the prior
// from the two GPS estimates and the dynamic GA's estimate of the other's local map frame in
// this vehicle's, beside the true one.
struct MergeStep {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/MergeStep";
  Header header;  // frame "<name>/local_map"
  double t_s = 0.0;
  Pose2D prior;
  Pose2D estimate;
  Pose2D truth;                     // the other's true local map frame in this one's
  double score = 0.0;               // the objective at the estimate
  double score_at_truth = 0.0;      // ... and at the truth
  bool reference_is_other = false;  // the other's map was the objective's reference
  std::uint64_t points = 0;         // occupied points the objective scores
  std::uint64_t evaluations = 0;    // objective evaluations in this period
};

// How a vehicle's run ended, topic /<name>/summary, once at its end (after its last maps).
struct VehicleSummary {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/VehicleSummary";
  Header header;
  std::string name;
  std::string other;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool interrupted = false;
  std::uint64_t scans = 0;
  double resolution_m = 0.0;   // of its grids (the OccupancyGrid messages carry it as float32)
  Pose2D truth_other_in_self;  // the other's start in this vehicle's start frame (truth)
  Pose2D start_truth;
  Pose2D other_start_truth;
  double first_merge_s = -1.0;  // −1: never merged
  std::uint64_t dds_dropped_maps = 0;
  std::uint64_t dds_dropped_poses = 0;
  std::uint64_t dds_dropped_objects = 0;
};

// One moving object a vehicle detected (§IV): its points' centroid and extent in the frame of
// the message that holds it. The same layout as the DDS type the vehicles exchange.
struct MovingObject {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/MovingObject";
  Point centroid;
  Point min;
  Point max;
  std::uint32_t points = 0;
};

// A vehicle's moving objects, as the other vehicle publishes them over DDS
// (rt/<robot>/moving_objects); frame: the publisher's local map.
struct MovingObjects {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/MovingObjects";
  Header header;
  std::vector<MovingObject> objects;
};

// One input a vehicle read from its sensors, topic /<name>/input, in the order it read them: the
// values exactly as the vehicle used them (the LaserScan and the other viewers' messages round
// some to float32), so that a replay feeds the same numbers. For replay (docs/recording.md).
struct VehicleInput {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/VehicleInput";
  // scan: values = angle_min, angle_increment, max_range; ranges = the beams.
  // gps_fix: values = x, z (W's ground plane, m), the receiver's SD.
  // heading: values = the start heading (rad). increment: values = x, y, θ since the last scan.
  static constexpr std::uint8_t kScan = 0, kGpsFix = 1, kHeading = 2, kIncrement = 3;
  Header header;  // the input's time (heading: the start)
  std::uint8_t kind = kScan;
  double t_s = 0.0;  // the same time in seconds, as the vehicle counts it
  std::vector<double> values;
  std::vector<float> ranges;
};

// What a vehicle took from the other vehicle over DDS in one exchange period, topic
// /<name>/peer_exchange: every valid sample in the order it was taken, exactly as it arrived, and
// the link's counts of invalid samples dropped so far. A replay answers the exchange from it.
struct PeerExchange {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/PeerExchange";
  Header header;  // the period's time; frame "<name>/local_map"
  double t_s = 0.0;
  std::vector<OccupancyGrid> maps;
  std::vector<Odometry> poses;
  std::vector<MovingObjects> objects;
  std::uint64_t dropped_maps = 0;
  std::uint64_t dropped_poses = 0;
  std::uint64_t dropped_objects = 0;
};

// What a run is, topic /run/info, once at its start (transient local for late joiners).
struct RunInfo {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/RunInfo";
  Header header;
  std::string scenario;
  std::uint64_t seed = 0;
  std::vector<Point2> waypoints;        // in W, in plan order
  std::vector<Segment2> scene_outline;  // walls and outlines for a top view (simulation)
  std::vector<NamedPoint2> obstacles;   // landmarks the navigator keeps clear of
};

// How a run ended and what it counted, topic /run/summary, once at its end.
struct RunSummary {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/RunSummary";
  Header header;
  std::uint64_t features_initialised = 0;
  std::uint64_t features_deleted = 0;
  std::uint64_t measurements = 0;         // accepted updates
  std::uint64_t failed_measurements = 0;  // searches that found nothing or were gated out
  std::uint64_t fixation_switches = 0;    // saccades from one feature to another
  std::uint64_t acquisition_failures = 0;
  std::uint64_t saccades_refused = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  // The head controller was lost (head_link_lost) or latched a fault on a head axis
  // (head_faulted) at that robot time; the message says where and why.
  bool head_link_lost = false;
  double head_link_lost_at_s = 0.0;
  std::string head_link_lost_message;
  bool head_faulted = false;
  double head_faulted_at_s = 0.0;
  std::string head_faulted_message;
  // Numbers of the run's own (refixation, final selection, how it ended), in the order they
  // arose.
  std::vector<std::string> metric_names;
  std::vector<double> metric_values;
};

// One headlink frame as it crossed the link between the host and the head controller, topic
// /headlink/frames, in both directions: a CAN frame (its 29-bit identifier and data) or one
// stream frame (COBS-encoded, with its 0x00 delimiter: what `vergence head decode --stream`
// reads), the bytes exactly as they went out or came in, also when they do not decode. The
// channel's metadata names the catalogue they were written with (docs/recording.md).
struct HeadlinkFrame {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/HeadlinkFrame";
  static constexpr std::uint8_t kHostToNode = 0, kNodeToHost = 1;
  static constexpr std::uint8_t kCanClassic = 0, kCanFd = 1, kSerial = 2, kUsb = 3;
  Header header;  // stamp: when the host sent it, or read it from the transport
  std::uint8_t direction = kHostToNode;
  std::uint8_t transport = kCanClassic;
  std::uint32_t can_id = 0;   // CAN only
  bool can_extended = false;  // CAN only: a 29-bit identifier (every headlink frame has one)
  std::vector<std::uint8_t> data;
};

// The head controller as the host sees it over headlink, topic /head/status, about 10 Hz and at
// once when the link or the node's mode changes: what the node's telemetry says (its mode,
// health and faults from NodeStatus; each head axis's mode, faults and position from
// AxisStates), the target the host last commanded each axis to (Saccade, MoveAxis) and the
// link's counters. Built from the frames themselves (robot::HeadStatusTracker), so a run, a
// monitor and a replay of /headlink/frames say the same.
struct HeadStatus {
  static constexpr std::string_view kRosType = "vergence_msgs/msg/HeadStatus";
  Header header;          // stamp: the frame that made this status
  bool link_up = false;   // a frame came from the node within headlink's offline time
  double silent_s = 0.0;  // since the last frame from the node (since the first frame sent, before)
  std::string node_mode;  // NodeMode name; "" before the first NodeStatus
  std::string health;     // Health name; "" before the first NodeStatus
  std::vector<std::string> active_faults;  // the node's active FaultCode names
  std::vector<std::string> axis_names;    // head_pan, head_elevation, head_vergence_left, ..._right
  std::vector<std::string> axis_modes;    // AxisMode name per axis ("" before the first AxisStates)
  std::vector<std::string> axis_faults;   // per axis: its fault names joined with ", ", "" none
  std::vector<double> measured_position;  // rad, per axis (NaN before the first AxisStates)
  std::vector<double> commanded_position;  // rad, per axis: the last target sent; NaN when none
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t decode_errors = 0;   // frames or messages of the node that did not decode
  std::uint64_t telemetry_lost = 0;  // AxisStates and NodeStatus missing by sequence number
};

}  // namespace vergence::topics
