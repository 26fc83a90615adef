// The fields of every message of the stream, in the order of its ROS 2 definition:
// fields(message, f) calls f("name", message.name) for each, on a const or a mutable message.
// A sink walks a message with it — the CDR writer and reader, the ros2msg schema text, JSON for
// a browser — so a field added to a message is added here once, and every sink follows.
#pragma once

#include <concepts>
#include <type_traits>

#include "vergence/topics/ros_messages.hpp"
#include "vergence/topics/vergence_messages.hpp"

namespace vergence::topics {

// A message type with its fields listed here.
template <class T>
concept RosMessage = requires {
  T::kRosType;
};

#define VERGENCE_TOPICS_FIELDS(Type)                  \
  template <class M, class F>                         \
  requires std::same_as<std::remove_const_t<M>, Type> \
  constexpr void fields(M& m, F&& f)

VERGENCE_TOPICS_FIELDS(Time) {
  f("sec", m.sec);
  f("nanosec", m.nanosec);
}
VERGENCE_TOPICS_FIELDS(Duration) {
  f("sec", m.sec);
  f("nanosec", m.nanosec);
}
VERGENCE_TOPICS_FIELDS(Header) {
  f("stamp", m.stamp);
  f("frame_id", m.frame_id);
}
VERGENCE_TOPICS_FIELDS(ColorRGBA) {
  f("r", m.r);
  f("g", m.g);
  f("b", m.b);
  f("a", m.a);
}
VERGENCE_TOPICS_FIELDS(Point) {
  f("x", m.x);
  f("y", m.y);
  f("z", m.z);
}
VERGENCE_TOPICS_FIELDS(Vector3) {
  f("x", m.x);
  f("y", m.y);
  f("z", m.z);
}
VERGENCE_TOPICS_FIELDS(Quaternion) {
  f("x", m.x);
  f("y", m.y);
  f("z", m.z);
  f("w", m.w);
}
VERGENCE_TOPICS_FIELDS(Pose2D) {
  f("x", m.x);
  f("y", m.y);
  f("theta", m.theta);
}
VERGENCE_TOPICS_FIELDS(Pose) {
  f("position", m.position);
  f("orientation", m.orientation);
}
VERGENCE_TOPICS_FIELDS(PoseWithCovariance) {
  f("pose", m.pose);
  f("covariance", m.covariance);
}
VERGENCE_TOPICS_FIELDS(PoseWithCovarianceStamped) {
  f("header", m.header);
  f("pose", m.pose);
}
VERGENCE_TOPICS_FIELDS(Twist) {
  f("linear", m.linear);
  f("angular", m.angular);
}
VERGENCE_TOPICS_FIELDS(TwistWithCovariance) {
  f("twist", m.twist);
  f("covariance", m.covariance);
}
VERGENCE_TOPICS_FIELDS(Transform) {
  f("translation", m.translation);
  f("rotation", m.rotation);
}
VERGENCE_TOPICS_FIELDS(TransformStamped) {
  f("header", m.header);
  f("child_frame_id", m.child_frame_id);
  f("transform", m.transform);
}
VERGENCE_TOPICS_FIELDS(TFMessage) {
  f("transforms", m.transforms);
}
VERGENCE_TOPICS_FIELDS(Odometry) {
  f("header", m.header);
  f("child_frame_id", m.child_frame_id);
  f("pose", m.pose);
  f("twist", m.twist);
}
VERGENCE_TOPICS_FIELDS(MapMetaData) {
  f("map_load_time", m.map_load_time);
  f("resolution", m.resolution);
  f("width", m.width);
  f("height", m.height);
  f("origin", m.origin);
}
VERGENCE_TOPICS_FIELDS(OccupancyGrid) {
  f("header", m.header);
  f("info", m.info);
  f("data", m.data);
}
VERGENCE_TOPICS_FIELDS(Image) {
  f("header", m.header);
  f("height", m.height);
  f("width", m.width);
  f("encoding", m.encoding);
  f("is_bigendian", m.is_bigendian);
  f("step", m.step);
  f("data", m.data);
}
VERGENCE_TOPICS_FIELDS(CompressedImage) {
  f("header", m.header);
  f("format", m.format);
  f("data", m.data);
}
VERGENCE_TOPICS_FIELDS(RegionOfInterest) {
  f("x_offset", m.x_offset);
  f("y_offset", m.y_offset);
  f("height", m.height);
  f("width", m.width);
  f("do_rectify", m.do_rectify);
}
VERGENCE_TOPICS_FIELDS(CameraInfo) {
  f("header", m.header);
  f("height", m.height);
  f("width", m.width);
  f("distortion_model", m.distortion_model);
  f("d", m.d);
  f("k", m.k);
  f("r", m.r);
  f("p", m.p);
  f("binning_x", m.binning_x);
  f("binning_y", m.binning_y);
  f("roi", m.roi);
}
VERGENCE_TOPICS_FIELDS(JointState) {
  f("header", m.header);
  f("name", m.name);
  f("position", m.position);
  f("velocity", m.velocity);
  f("effort", m.effort);
}
VERGENCE_TOPICS_FIELDS(LaserScan) {
  f("header", m.header);
  f("angle_min", m.angle_min);
  f("angle_max", m.angle_max);
  f("angle_increment", m.angle_increment);
  f("time_increment", m.time_increment);
  f("scan_time", m.scan_time);
  f("range_min", m.range_min);
  f("range_max", m.range_max);
  f("ranges", m.ranges);
  f("intensities", m.intensities);
}
VERGENCE_TOPICS_FIELDS(NavSatStatus) {
  f("status", m.status);
  f("service", m.service);
}
VERGENCE_TOPICS_FIELDS(NavSatFix) {
  f("header", m.header);
  f("status", m.status);
  f("latitude", m.latitude);
  f("longitude", m.longitude);
  f("altitude", m.altitude);
  f("position_covariance", m.position_covariance);
  f("position_covariance_type", m.position_covariance_type);
}
VERGENCE_TOPICS_FIELDS(UVCoordinate) {
  f("u", m.u);
  f("v", m.v);
}
VERGENCE_TOPICS_FIELDS(MeshFile) {
  f("filename", m.filename);
  f("data", m.data);
}
VERGENCE_TOPICS_FIELDS(Marker) {
  f("header", m.header);
  f("ns", m.ns);
  f("id", m.id);
  f("type", m.type);
  f("action", m.action);
  f("pose", m.pose);
  f("scale", m.scale);
  f("color", m.color);
  f("lifetime", m.lifetime);
  f("frame_locked", m.frame_locked);
  f("points", m.points);
  f("colors", m.colors);
  f("texture_resource", m.texture_resource);
  f("texture", m.texture);
  f("uv_coordinates", m.uv_coordinates);
  f("text", m.text);
  f("mesh_resource", m.mesh_resource);
  f("mesh_file", m.mesh_file);
  f("mesh_use_embedded_materials", m.mesh_use_embedded_materials);
}
VERGENCE_TOPICS_FIELDS(MarkerArray) {
  f("markers", m.markers);
}
VERGENCE_TOPICS_FIELDS(Log) {
  f("stamp", m.stamp);
  f("level", m.level);
  f("name", m.name);
  f("msg", m.msg);
  f("file", m.file);
  f("function", m.function);
  f("line", m.line);
}
VERGENCE_TOPICS_FIELDS(GroundPose) {
  f("x_m", m.x_m);
  f("z_m", m.z_m);
  f("phi_rad", m.phi_rad);
}
VERGENCE_TOPICS_FIELDS(ActiveStep) {
  f("header", m.header);
  f("estimate", m.estimate);
  f("pose_covariance", m.pose_covariance);
  f("truth", m.truth);
  f("has_fixation", m.has_fixation);
  f("fixated_id", m.fixated_id);
  f("measured", m.measured);
  f("visible_ids", m.visible_ids);
  f("visible_volumes", m.visible_volumes);
}
VERGENCE_TOPICS_FIELDS(Feature) {
  f("id", m.id);
  f("label", m.label);
  f("kind", m.kind);
  f("position", m.position);
  f("covariance", m.covariance);
  f("has_truth", m.has_truth);
  f("truth", m.truth);
  f("attempts", m.attempts);
  f("successes", m.successes);
}
VERGENCE_TOPICS_FIELDS(FeatureMap) {
  f("header", m.header);
  f("caption", m.caption);
  f("estimate", m.estimate);
  f("pose_covariance", m.pose_covariance);
  f("truth", m.truth);
  f("features", m.features);
}
VERGENCE_TOPICS_FIELDS(Point2) {
  f("x_m", m.x_m);
  f("z_m", m.z_m);
}
VERGENCE_TOPICS_FIELDS(Segment2) {
  f("x0_m", m.x0_m);
  f("z0_m", m.z0_m);
  f("x1_m", m.x1_m);
  f("z1_m", m.z1_m);
}
VERGENCE_TOPICS_FIELDS(NamedPoint2) {
  f("label", m.label);
  f("x_m", m.x_m);
  f("z_m", m.z_m);
}
VERGENCE_TOPICS_FIELDS(RunInfo) {
  f("header", m.header);
  f("scenario", m.scenario);
  f("seed", m.seed);
  f("waypoints", m.waypoints);
  f("scene_outline", m.scene_outline);
  f("obstacles", m.obstacles);
}
VERGENCE_TOPICS_FIELDS(RunSummary) {
  f("header", m.header);
  f("features_initialised", m.features_initialised);
  f("features_deleted", m.features_deleted);
  f("measurements", m.measurements);
  f("failed_measurements", m.failed_measurements);
  f("fixation_switches", m.fixation_switches);
  f("acquisition_failures", m.acquisition_failures);
  f("saccades_refused", m.saccades_refused);
  f("sim_time_s", m.sim_time_s);
  f("wall_time_s", m.wall_time_s);
  f("head_link_lost", m.head_link_lost);
  f("head_link_lost_at_s", m.head_link_lost_at_s);
  f("head_link_lost_message", m.head_link_lost_message);
  f("head_faulted", m.head_faulted);
  f("head_faulted_at_s", m.head_faulted_at_s);
  f("head_faulted_message", m.head_faulted_message);
  f("metric_names", m.metric_names);
  f("metric_values", m.metric_values);
}

VERGENCE_TOPICS_FIELDS(PortCall) {
  f("header", m.header);
  f("seq", m.seq);
  f("call", m.call);
  f("args", m.args);
  f("result", m.result);
  f("outcome", m.outcome);
  f("text", m.text);
  f("error_args", m.error_args);
}
VERGENCE_TOPICS_FIELDS(VehicleStep) {
  f("header", m.header);
  f("t_s", m.t_s);
  f("truth", m.truth);
  f("local", m.local);
  f("global", m.global);
}
VERGENCE_TOPICS_FIELDS(MergeStep) {
  f("header", m.header);
  f("t_s", m.t_s);
  f("prior", m.prior);
  f("estimate", m.estimate);
  f("truth", m.truth);
  f("score", m.score);
  f("score_at_truth", m.score_at_truth);
  f("reference_is_other", m.reference_is_other);
  f("points", m.points);
  f("evaluations", m.evaluations);
}
VERGENCE_TOPICS_FIELDS(VehicleSummary) {
  f("header", m.header);
  f("name", m.name);
  f("other", m.other);
  f("sim_time_s", m.sim_time_s);
  f("wall_time_s", m.wall_time_s);
  f("interrupted", m.interrupted);
  f("scans", m.scans);
  f("resolution_m", m.resolution_m);
  f("truth_other_in_self", m.truth_other_in_self);
  f("start_truth", m.start_truth);
  f("other_start_truth", m.other_start_truth);
  f("first_merge_s", m.first_merge_s);
  f("dds_dropped_maps", m.dds_dropped_maps);
  f("dds_dropped_poses", m.dds_dropped_poses);
  f("dds_dropped_objects", m.dds_dropped_objects);
}
VERGENCE_TOPICS_FIELDS(HeadlinkFrame) {
  f("header", m.header);
  f("direction", m.direction);
  f("transport", m.transport);
  f("can_id", m.can_id);
  f("can_extended", m.can_extended);
  f("data", m.data);
}

VERGENCE_TOPICS_FIELDS(HeadStatus) {
  f("header", m.header);
  f("link_up", m.link_up);
  f("silent_s", m.silent_s);
  f("node_mode", m.node_mode);
  f("health", m.health);
  f("active_faults", m.active_faults);
  f("axis_names", m.axis_names);
  f("axis_modes", m.axis_modes);
  f("axis_faults", m.axis_faults);
  f("measured_position", m.measured_position);
  f("commanded_position", m.commanded_position);
  f("frames_sent", m.frames_sent);
  f("frames_received", m.frames_received);
  f("decode_errors", m.decode_errors);
  f("telemetry_lost", m.telemetry_lost);
}

VERGENCE_TOPICS_FIELDS(MovingObject) {
  f("centroid", m.centroid);
  f("min", m.min);
  f("max", m.max);
  f("points", m.points);
}
VERGENCE_TOPICS_FIELDS(MovingObjects) {
  f("header", m.header);
  f("objects", m.objects);
}
VERGENCE_TOPICS_FIELDS(VehicleInput) {
  f("header", m.header);
  f("kind", m.kind);
  f("t_s", m.t_s);
  f("values", m.values);
  f("ranges", m.ranges);
}
VERGENCE_TOPICS_FIELDS(PeerExchange) {
  f("header", m.header);
  f("t_s", m.t_s);
  f("maps", m.maps);
  f("poses", m.poses);
  f("objects", m.objects);
  f("dropped_maps", m.dropped_maps);
  f("dropped_poses", m.dropped_poses);
  f("dropped_objects", m.dropped_objects);
}

VERGENCE_TOPICS_FIELDS(ImageEllipse) {
  f("u_px", m.u_px);
  f("v_px", m.v_px);
  f("cov_uu_px2", m.cov_uu_px2);
  f("cov_uv_px2", m.cov_uv_px2);
  f("cov_vv_px2", m.cov_vv_px2);
}
VERGENCE_TOPICS_FIELDS(FeatureSearch) {
  f("header", m.header);
  f("feature_id", m.feature_id);
  f("n_sigma", m.n_sigma);
  f("left", m.left);
  f("right", m.right);
  f("found", m.found);
  f("failure", m.failure);
  f("left_match_u_px", m.left_match_u_px);
  f("left_match_v_px", m.left_match_v_px);
  f("right_match_u_px", m.right_match_u_px);
  f("right_match_v_px", m.right_match_v_px);
  f("left_matched", m.left_matched);
  f("right_matched", m.right_matched);
}

#undef VERGENCE_TOPICS_FIELDS

}  // namespace vergence::topics
