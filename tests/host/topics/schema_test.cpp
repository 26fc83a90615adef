// The ros2msg schemas derived from fields.hpp, against the ROS 2 definitions they must equal.
#include "vergence/topics/schema.hpp"

#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <variant>

#include "vergence/topics/bus.hpp"

namespace {

namespace topics = vergence::topics;

const std::string kRule(80, '=');

TEST(Schema, PoseWithCovarianceStampedIsRos2sDefinitionWithItsDependencies) {
  const std::string want =
      "std_msgs/Header header\n"
      "geometry_msgs/PoseWithCovariance pose\n" +
      kRule +
      "\nMSG: std_msgs/Header\n"
      "builtin_interfaces/Time stamp\n"
      "string frame_id\n" +
      kRule +
      "\nMSG: builtin_interfaces/Time\n"
      "int32 sec\n"
      "uint32 nanosec\n" +
      kRule +
      "\nMSG: geometry_msgs/PoseWithCovariance\n"
      "geometry_msgs/Pose pose\n"
      "float64[36] covariance\n" +
      kRule +
      "\nMSG: geometry_msgs/Pose\n"
      "geometry_msgs/Point position\n"
      "geometry_msgs/Quaternion orientation\n" +
      kRule +
      "\nMSG: geometry_msgs/Point\n"
      "float64 x\nfloat64 y\nfloat64 z\n" +
      kRule +
      "\nMSG: geometry_msgs/Quaternion\n"
      "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
  EXPECT_EQ(topics::ros2msg_schema<topics::PoseWithCovarianceStamped>(), want);
}

std::string own_definition(const std::string& schema) {
  return schema.substr(0, schema.find(kRule));
}

TEST(Schema, SensorMessagesHaveTheirRos2Fields) {
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::LaserScan>()),
            "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\n"
            "float32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\n"
            "float32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::Image>()),
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
            "uint8 is_bigendian\nuint32 step\nuint8[] data\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::CameraInfo>()),
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
            "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
            "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::JointState>()),
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
            "float64[] effort\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::NavSatFix>()),
            "std_msgs/Header header\nsensor_msgs/NavSatStatus status\nfloat64 latitude\n"
            "float64 longitude\nfloat64 altitude\nfloat64[9] position_covariance\n"
            "uint8 position_covariance_type\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::Log>()),
            "builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n"
            "string function\nuint32 line\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::OccupancyGrid>()),
            "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::Pose2D>()),
            "float64 x\nfloat64 y\nfloat64 theta\n");
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::TFMessage>()),
            "geometry_msgs/TransformStamped[] transforms\n");
}

TEST(Schema, MarkerArrayCarriesEveryTypeMarkerUsesOnce) {
  const std::string s = topics::ros2msg_schema<topics::MarkerArray>();
  EXPECT_EQ(own_definition(s), "visualization_msgs/Marker[] markers\n");
  for (const char* dep : {"visualization_msgs/Marker", "std_msgs/Header", "builtin_interfaces/Time",
                          "geometry_msgs/Pose", "geometry_msgs/Vector3", "std_msgs/ColorRGBA",
                          "builtin_interfaces/Duration", "sensor_msgs/CompressedImage",
                          "visualization_msgs/UVCoordinate", "visualization_msgs/MeshFile"}) {
    const std::string line = "\nMSG: " + std::string{dep} + "\n";
    const auto at = s.find(line);
    EXPECT_NE(at, std::string::npos) << dep;
    EXPECT_EQ(s.find(line, at + 1), std::string::npos) << dep << " twice";
  }
}

TEST(Schema, EveryPublishedTypeHasOne) {
  const auto check = [](auto tag) {
    using T = decltype(tag);
    const std::string s = topics::ros2msg_schema<T>();
    EXPECT_FALSE(s.empty()) << T::kRosType;
    EXPECT_EQ(s.back(), '\n') << T::kRosType;
  };
  std::apply(
      [&](auto... t) { (check(t), ...); },
      std::tuple<topics::PoseWithCovarianceStamped, topics::TFMessage, topics::Odometry,
                 topics::OccupancyGrid, topics::Image, topics::CameraInfo, topics::JointState,
                 topics::LaserScan, topics::NavSatFix, topics::MarkerArray, topics::Log,
                 topics::ActiveStep, topics::FeatureMap, topics::RunInfo, topics::RunSummary,
                 topics::PortCall, topics::VehicleStep, topics::MergeStep, topics::VehicleSummary,
                 topics::VehicleInput, topics::PeerExchange, topics::FeatureSearch,
                 topics::HeadlinkFrame, topics::HeadStatus>{});
  EXPECT_EQ(std::variant_size_v<topics::Payload>, 24U) << "a new payload type: list it above";
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::ActiveStep>()),
            "std_msgs/Header header\nvergence_msgs/GroundPose estimate\n"
            "float64[9] pose_covariance\nvergence_msgs/GroundPose truth\nbool has_fixation\n"
            "uint32 fixated_id\nbool measured\nuint32[] visible_ids\nfloat64[] visible_volumes\n");
}

// What `ros2 bag` and Foxglove read a headlink frame by: the bytes as uint8[] (a byte array in
// rosmsg2-serialization, not a list of numbers), the direction and transport as their codes.
TEST(Schema, AHeadlinkFrameIsItsStampDirectionTransportCanIdAndBytes) {
  EXPECT_EQ(own_definition(topics::ros2msg_schema<topics::HeadlinkFrame>()),
            "std_msgs/Header header\nuint8 direction\nuint8 transport\nuint32 can_id\n"
            "bool can_extended\nuint8[] data\n");
}

TEST(Fields, AMutableMessageCanBeFilledFieldByField) {
  topics::Point p;
  double v = 1.0;
  topics::fields(p, [&](std::string_view, double& x) { x = v++; });
  EXPECT_EQ(p.x, 1.0);
  EXPECT_EQ(p.y, 2.0);
  EXPECT_EQ(p.z, 3.0);
}

}  // namespace
