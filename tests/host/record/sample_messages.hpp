// One message of every type the stream publishes, with values a decoder can get wrong (signs,
// fractions, strings in sequences, nested sequences, fixed arrays), for the TopicWriter test
// and the test with readers we did not write. The values checked there are named here.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "vergence/topics/bus.hpp"

namespace vergence::record::test {

struct SampleMessage {
  std::string topic;
  topics::Payload payload;
};

inline topics::Header sample_header(const std::string& frame) {
  topics::Header h;
  h.stamp.sec = 12;
  h.stamp.nanosec = 345'000'000;
  h.frame_id = frame;
  return h;
}

inline topics::SharedBytes sample_pixels(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> bytes(n);
  for (std::size_t i = 0; i < n; ++i)
    bytes[i] = static_cast<std::uint8_t>(seed + 3 * i);
  return topics::SharedBytes::copy_of(bytes.data(), bytes.size());
}

inline std::vector<SampleMessage> sample_messages() {
  namespace t = topics;
  std::vector<SampleMessage> out;

  t::Image mono;
  mono.header = sample_header("left_camera_optical_frame");
  mono.height = 4;
  mono.width = 8;
  mono.encoding = "mono8";
  mono.step = 8;
  mono.data = sample_pixels(32, 10);
  out.push_back({"/camera/left/image_raw", mono});
  t::Image rgb = mono;
  rgb.header.frame_id = "right_camera_optical_frame";
  rgb.encoding = "rgb8";
  rgb.step = 24;
  rgb.data = sample_pixels(96, 20);
  out.push_back({"/camera/right/image_raw", rgb});

  t::CameraInfo info;
  info.header = sample_header("left_camera_optical_frame");
  info.height = 480;
  info.width = 640;
  info.distortion_model = "plumb_bob";
  info.d = {-0.25, 0.125, 0.001, -0.002, 0.0};
  info.k = {500.5, 0, 320.25, 0, 501.5, 240.75, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {500.5, 0, 320.25, 0, 0, 501.5, 240.75, 0, 0, 0, 1, 0};
  info.roi.width = 7;
  info.roi.do_rectify = true;
  out.push_back({"/camera/left/camera_info", info});

  t::JointState joints;
  joints.header = sample_header("");
  joints.name = {"head_pan", "head_elevation", "head_vergence_left", "head_vergence_right"};
  joints.position = {0.5, -0.25, 0.125, -0.0625};
  out.push_back({"/joint_states", joints});

  t::TFMessage tf;
  t::TransformStamped map_odom;
  map_odom.header = sample_header("map");
  map_odom.child_frame_id = "odom";
  map_odom.transform.translation = {1.5, -2.5, 0.0};
  map_odom.transform.rotation = {0.0, 0.0, 0.6, 0.8};
  tf.transforms.push_back(map_odom);
  t::TransformStamped odom_base = map_odom;
  odom_base.header.frame_id = "odom";
  odom_base.child_frame_id = "base_link";
  odom_base.transform.translation.x = 3.25;
  tf.transforms.push_back(odom_base);
  out.push_back({"/tf", tf});

  t::PoseWithCovarianceStamped pose;
  pose.header = sample_header("map");
  pose.pose.pose.position = {1.25, -0.5, 0.0};
  pose.pose.covariance[0] = 0.01;
  pose.pose.covariance[7] = 0.02;
  pose.pose.covariance[35] = 0.003;
  out.push_back({"/slam/pose", pose});

  t::Odometry odom;
  odom.header = sample_header("odom");
  odom.child_frame_id = "base_link";
  odom.pose.pose.position.x = 4.5;
  odom.twist.twist.linear.x = 0.3;
  odom.twist.twist.angular.z = -0.15;
  out.push_back({"/odom", odom});

  t::OccupancyGrid grid;
  grid.header = sample_header("a/local_map");
  grid.info.resolution = 0.05F;
  grid.info.width = 3;
  grid.info.height = 2;
  grid.info.origin.position = {-1.0, -2.0, 0.0};
  grid.data = {-1, 0, 100, 50, -1, 7};
  out.push_back({"/a/local_map", grid});

  t::LaserScan scan;
  scan.header = sample_header("a/laser");
  scan.angle_min = -1.5F;
  scan.angle_max = 1.5F;
  scan.angle_increment = 0.75F;
  scan.range_max = 30.0F;
  scan.ranges = {1.0F, 2.5F, 4.0F, 8.25F, 16.5F};
  out.push_back({"/a/scan", scan});

  t::NavSatFix fix;
  fix.header = sample_header("a/gps");
  fix.status.status = t::NavSatStatus::kStatusFix;
  fix.latitude = 48.858844;
  fix.longitude = 2.294351;
  fix.altitude = 35.5;
  fix.position_covariance = {4, 0, 0, 0, 4, 0, 0, 0, 9};
  fix.position_covariance_type = t::NavSatFix::kCovarianceDiagonalKnown;
  out.push_back({"/a/fix", fix});

  t::MarkerArray markers;
  t::Marker m;
  m.header = sample_header("map");
  m.ns = "landmarks";
  m.id = 17;
  m.type = t::Marker::kSphere;
  m.scale = {0.3, 0.2, 0.1};
  m.color = {1.0F, 0.5F, 0.0F, 1.0F};
  m.points = {{0, 0, 0}, {1, 2.5, 3}};
  m.text = "door-left";
  markers.markers.push_back(m);
  t::Marker label = m;
  label.id = 18;
  label.type = t::Marker::kTextViewFacing;
  label.text = "label 18";
  markers.markers.push_back(label);
  out.push_back({"/slam/landmarks", markers});

  t::Log log;
  log.stamp.sec = 99;
  log.level = t::Log::kError;
  log.name = "vergence.run";
  log.msg = "head controller lost: no reply for 250 ms";
  log.file = "pipeline.cpp";
  log.function = "run";
  log.line = 321;
  out.push_back({"/rosout", log});

  t::ActiveStep step;
  step.header = sample_header("world");
  step.estimate = {0.125, 2.5, -0.0625};
  step.pose_covariance = {1e-4, 0, 0, 0, 2e-4, 0, 0, 0, 3e-6};
  step.has_fixation = true;
  step.fixated_id = 4;
  step.measured = true;
  step.visible_ids = {1, 4, 9};
  step.visible_volumes = {0.001, 0.0025, 0.5};
  out.push_back({"/slam/step", step});

  t::FeatureMap features;
  features.header = sample_header("world");
  features.caption = "t = 30 s";
  t::Feature f;
  f.id = 4;
  f.label = "door-left";
  f.kind = "prior";
  f.position = {1.0, 1.5, 6.0};
  f.covariance[0] = 0.04;
  f.attempts = 12;
  f.successes = 11;
  features.features.push_back(f);
  out.push_back({"/slam/features", features});

  t::RunInfo run;
  run.header = sample_header("world");
  run.scenario = "corridor-round-trip";
  run.seed = 12345678901234ull;  // more than 2^32: a uint64 all the way
  run.waypoints = {{0.0, 2.0}, {0.5, 6.0}};
  run.obstacles = {{"pillar", 1.0, 3.0}};
  out.push_back({"/run/info", run});

  t::RunSummary summary;
  summary.header = sample_header("");
  summary.measurements = 250;
  summary.sim_time_s = 61.5;
  summary.head_faulted = true;
  summary.head_faulted_message = "pan: following error";
  summary.metric_names = {"refixations", "final_selection"};
  summary.metric_values = {3, 0.75};
  out.push_back({"/run/summary", summary});

  t::PortCall call;
  call.header = sample_header("");
  call.seq = 17;
  call.call = t::PortCall::kCapture;
  call.args = {0.25};
  call.result = {1.5, 0.1, -0.2, 0.05, -0.05, 1, 1, 1};
  call.outcome = t::PortCall::kReturned;
  out.push_back({"/robot/port", call});

  t::VehicleStep vstep;
  vstep.header = sample_header("a/local_map");
  vstep.t_s = 0.30000000000000004;  // not a round number of nanoseconds: kept as it is
  vstep.truth = {10.0, -2.0, 0.5};
  vstep.local = {1.0, 0.25, 0.0625};
  vstep.global = {9.5, -1.75, 0.5};
  out.push_back({"/a/step", vstep});

  t::MergeStep merge;
  merge.header = sample_header("a/local_map");
  merge.t_s = 4.5;
  merge.estimate = {-12.0, 3.5, 0.25};
  merge.score = 0.75;
  merge.reference_is_other = true;
  merge.evaluations = 5000;
  out.push_back({"/a/merge", merge});

  t::VehicleSummary vsum;
  vsum.header = sample_header("a/local_map");
  vsum.name = "a";
  vsum.other = "b";
  vsum.scans = 221;
  vsum.first_merge_s = 0.5;
  out.push_back({"/a/summary", vsum});

  t::VehicleInput input;
  input.header = sample_header("a/laser");
  input.kind = t::VehicleInput::kScan;
  input.t_s = 0.1;
  input.values = {-2.356194490192345, 0.008726646259971648, 30.0};
  input.ranges = {4.5F, std::numeric_limits<float>::infinity(), 29.75F};
  out.push_back({"/a/input", input});

  t::PeerExchange exchange;
  exchange.header = sample_header("a/local_map");
  exchange.t_s = 0.5;
  exchange.maps.push_back(grid);
  exchange.poses.push_back(odom);
  t::MovingObjects objects;
  objects.header = sample_header("b/map");
  objects.objects.push_back({{1.0, 2.0, 0.0}, {0.5, 1.5, 0.0}, {1.5, 2.5, 0.0}, 12});
  exchange.objects.push_back(objects);
  exchange.dropped_objects = 1;
  out.push_back({"/a/peer_exchange", exchange});
  topics::HeadlinkFrame frame;
  frame.header = sample_header("");
  frame.direction = topics::HeadlinkFrame::kNodeToHost;
  frame.transport = topics::HeadlinkFrame::kCanFd;
  frame.can_id = 0x1234567;
  frame.can_extended = true;
  frame.data = {0x00, 0x7f, 0x80, 0xff, 0x01};
  out.push_back({"/headlink/frames", frame});
  return out;
}

}  // namespace vergence::record::test
