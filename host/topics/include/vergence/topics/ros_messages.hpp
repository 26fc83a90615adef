// The ROS 2 messages the pipelines publish, field for field: each struct here is the message
// named in its kRosType (the definitions of ROS 2 Humble and later: builtin_interfaces,
// std_msgs, geometry_msgs, tf2_msgs, nav_msgs, sensor_msgs, visualization_msgs,
// rcl_interfaces), with the same field names, the same order and the same numeric types, so
// that a sink serialises one to CDR (the recorder, the live server, the ROS 2 publisher) by
// walking the fields, with no mapping of its own. Fixed-size arrays of the definitions are
// std::array, unbounded ones std::vector; the one large payload, an image's pixels, is shared
// (SharedBytes), never copied between sinks.
//
// Frames per REP-103 (x forward, y left, z up; angles counter-clockwise) and REP-105 (map, odom,
// base_link): see frames.hpp for the names and convert.hpp for the way from the paper's world
// frame W (x left, y up, z forward) into them.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::topics {

// --- builtin_interfaces, std_msgs -----------------------------------------------------------

struct Time {
  static constexpr std::string_view kRosType = "builtin_interfaces/msg/Time";
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;

  // Robot time in seconds (non-negative, below 2^31 s), rounded to the nanosecond.
  static Time from_seconds(double t_s);
  double seconds() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nanosec); }
  friend bool operator==(const Time&, const Time&) = default;
};

struct Duration {
  static constexpr std::string_view kRosType = "builtin_interfaces/msg/Duration";
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

struct Header {
  static constexpr std::string_view kRosType = "std_msgs/msg/Header";
  Time stamp;
  std::string frame_id;
};

struct ColorRGBA {
  static constexpr std::string_view kRosType = "std_msgs/msg/ColorRGBA";
  float r = 0.0F, g = 0.0F, b = 0.0F, a = 0.0F;
};

// --- geometry_msgs, tf2_msgs ----------------------------------------------------------------

struct Point {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Point";
  double x = 0.0, y = 0.0, z = 0.0;
};

struct Vector3 {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Vector3";
  double x = 0.0, y = 0.0, z = 0.0;
};

struct Quaternion {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Quaternion";
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};

// A pose in a plane (x, y, θ about +Z): the grid vehicles' own numbers, exactly.
struct Pose2D {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Pose2D";
  double x = 0.0, y = 0.0, theta = 0.0;
};

struct Pose {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Pose";
  Point position;
  Quaternion orientation;
};

// Row-major 6×6 over (x, y, z, rotation about X, about Y, about Z).
using Covariance6 = std::array<double, 36>;

struct PoseWithCovariance {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/PoseWithCovariance";
  Pose pose;
  Covariance6 covariance{};
};

struct PoseWithCovarianceStamped {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/PoseWithCovarianceStamped";
  Header header;
  PoseWithCovariance pose;
};

struct Twist {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Twist";
  Vector3 linear;
  Vector3 angular;
};

struct TwistWithCovariance {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/TwistWithCovariance";
  Twist twist;
  Covariance6 covariance{};
};

struct Transform {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/Transform";
  Vector3 translation;
  Quaternion rotation;
};

struct TransformStamped {
  static constexpr std::string_view kRosType = "geometry_msgs/msg/TransformStamped";
  Header header;  // the parent frame
  std::string child_frame_id;
  Transform transform;
};

struct TFMessage {
  static constexpr std::string_view kRosType = "tf2_msgs/msg/TFMessage";
  std::vector<TransformStamped> transforms;
};

// --- nav_msgs -------------------------------------------------------------------------------

struct Odometry {
  static constexpr std::string_view kRosType = "nav_msgs/msg/Odometry";
  Header header;               // the pose's frame (odom)
  std::string child_frame_id;  // the twist's frame (base_link)
  PoseWithCovariance pose;
  TwistWithCovariance twist;
};

struct MapMetaData {
  static constexpr std::string_view kRosType = "nav_msgs/msg/MapMetaData";
  Time map_load_time;
  float resolution = 0.0F;  // m/cell
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  Pose origin;  // of cell (0, 0)'s corner in the map frame
};

struct OccupancyGrid {
  static constexpr std::string_view kRosType = "nav_msgs/msg/OccupancyGrid";
  Header header;
  MapMetaData info;
  std::vector<std::int8_t> data;  // row-major from the origin, 0..100 occupied percent, -1 unknown
};

// --- sensor_msgs ----------------------------------------------------------------------------

// Bytes shared between the publisher and every sink: the owner keeps them alive (an image's
// buffer), data/size say where they are. Immutable once published.
struct SharedBytes {
  std::shared_ptr<const void> owner;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;

  static SharedBytes copy_of(const std::uint8_t* bytes, std::size_t n);
};

struct Image {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/Image";
  Header header;  // the camera's optical frame
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string encoding;  // "mono8", "bgr8", ... (sensor_msgs/image_encodings.hpp)
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;  // bytes per row
  SharedBytes data;
};

struct CompressedImage {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/CompressedImage";
  Header header;
  std::string format;
  std::vector<std::uint8_t> data;
};

struct RegionOfInterest {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/RegionOfInterest";
  std::uint32_t x_offset = 0, y_offset = 0, height = 0, width = 0;
  bool do_rectify = false;
};

struct CameraInfo {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/CameraInfo";
  Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string distortion_model;  // "plumb_bob" (k1, k2, t1, t2, k3)
  std::vector<double> d;
  std::array<double, 9> k{};   // row-major intrinsics
  std::array<double, 9> r{};   // rectification rotation
  std::array<double, 12> p{};  // row-major projection
  std::uint32_t binning_x = 0;
  std::uint32_t binning_y = 0;
  RegionOfInterest roi;
};

struct JointState {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/JointState";
  Header header;
  std::vector<std::string> name;
  std::vector<double> position;  // rad (revolute) or m
  std::vector<double> velocity;
  std::vector<double> effort;
};

struct LaserScan {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/LaserScan";
  Header header;
  float angle_min = 0.0F, angle_max = 0.0F, angle_increment = 0.0F;  // rad
  float time_increment = 0.0F, scan_time = 0.0F;                     // s
  float range_min = 0.0F, range_max = 0.0F;                          // m
  std::vector<float> ranges;
  std::vector<float> intensities;
};

struct NavSatStatus {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/NavSatStatus";
  static constexpr std::int8_t kStatusNoFix = -1, kStatusFix = 0;
  static constexpr std::uint16_t kServiceGps = 1;
  std::int8_t status = kStatusNoFix;
  std::uint16_t service = kServiceGps;
};

struct NavSatFix {
  static constexpr std::string_view kRosType = "sensor_msgs/msg/NavSatFix";
  static constexpr std::uint8_t kCovarianceUnknown = 0, kCovarianceApproximated = 1,
                                kCovarianceDiagonalKnown = 2, kCovarianceKnown = 3;
  Header header;
  NavSatStatus status;
  double latitude = 0.0, longitude = 0.0, altitude = 0.0;  // degrees, degrees, m
  std::array<double, 9> position_covariance{};             // ENU, m²
  std::uint8_t position_covariance_type = kCovarianceUnknown;
};

// --- visualization_msgs ---------------------------------------------------------------------

struct UVCoordinate {
  static constexpr std::string_view kRosType = "visualization_msgs/msg/UVCoordinate";
  float u = 0.0F, v = 0.0F;
};

struct MeshFile {
  static constexpr std::string_view kRosType = "visualization_msgs/msg/MeshFile";
  std::string filename;
  std::vector<std::uint8_t> data;
};

struct Marker {
  static constexpr std::string_view kRosType = "visualization_msgs/msg/Marker";
  // type
  static constexpr std::int32_t kArrow = 0, kCube = 1, kSphere = 2, kCylinder = 3, kLineStrip = 4,
                                kLineList = 5, kTextViewFacing = 9;
  // action
  static constexpr std::int32_t kAdd = 0, kDelete = 2, kDeleteAll = 3;
  Header header;
  std::string ns;
  std::int32_t id = 0;
  std::int32_t type = kSphere;
  std::int32_t action = kAdd;
  Pose pose;
  Vector3 scale;  // a sphere's full extent along its own axes, m
  ColorRGBA color;
  Duration lifetime;  // 0: forever
  bool frame_locked = false;
  std::vector<Point> points;
  std::vector<ColorRGBA> colors;
  std::string texture_resource;
  CompressedImage texture;
  std::vector<UVCoordinate> uv_coordinates;
  std::string text;
  std::string mesh_resource;
  MeshFile mesh_file;
  bool mesh_use_embedded_materials = false;
};

struct MarkerArray {
  static constexpr std::string_view kRosType = "visualization_msgs/msg/MarkerArray";
  std::vector<Marker> markers;
};

// --- rcl_interfaces -------------------------------------------------------------------------

struct Log {
  static constexpr std::string_view kRosType = "rcl_interfaces/msg/Log";
  static constexpr std::uint8_t kDebug = 10, kInfo = 20, kWarn = 30, kError = 40, kFatal = 50;
  Time stamp;
  std::uint8_t level = kInfo;
  std::string name;  // the logger: "vergence.run", ...
  std::string msg;
  std::string file;
  std::string function;
  std::uint32_t line = 0;
};

}  // namespace vergence::topics
