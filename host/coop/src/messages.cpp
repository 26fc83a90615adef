#include "vergence/coop/messages.hpp"

#include "vergence/grid/map_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>

namespace vergence::coop {
namespace {

topics::Time stream_time(const builtin_interfaces_msg_dds__Time_& t) {
  return {t.sec, t.nanosec};
}

builtin_interfaces_msg_dds__Time_ time_of(double stamp_s) {
  builtin_interfaces_msg_dds__Time_ t{};
  const double sec = std::floor(stamp_s);
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(std::min(999999999.0, (stamp_s - sec) * 1e9));
  return t;
}

// Yaw of a quaternion that must be a rotation about Z (a planar pose), or a reason.
bool planar_yaw(const topics::Quaternion& q, double& yaw, std::string& why) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3) {
    why = "orientation is not a unit quaternion";
    return false;
  }
  if (std::abs(q.x) > 1e-3 || std::abs(q.y) > 1e-3) {
    why = "orientation is not a rotation about Z (the maps are planar)";
    return false;
  }
  yaw = 2.0 * std::atan2(q.z, q.w);
  return true;
}

geometry_msgs_msg_dds__Quaternion_ quaternion_of(double yaw) {
  geometry_msgs_msg_dds__Quaternion_ q{};
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

bool finite_point(const topics::Point& p, double bound) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::abs(p.x) <= bound &&
         std::abs(p.y) <= bound && std::abs(p.z) <= bound;
}

bool frame_ok(const std::string& s, std::size_t max_len) {
  return s.size() <= max_len;
}

bool frame_ok(const char* s, std::size_t max_len) {
  return s != nullptr && strnlen(s, max_len + 1) <= max_len;
}

topics::Point point(const geometry_msgs_msg_dds__Point_& p) {
  return {p.x, p.y, p.z};
}

topics::Pose pose_of(const geometry_msgs_msg_dds__Pose_& p) {
  const auto& q = p.orientation;
  return {point(p.position), {q.x, q.y, q.z, q.w}};
}

template <class M>
std::variant<M, Rejected> refused(std::string why) {
  return Rejected{std::move(why)};
}

std::string too_long_frame(const char* what, const ValidationLimits& lim) {
  return std::string{what} + ": header.frame_id missing or longer than " +
         std::to_string(lim.max_frame_id);
}

// Results of a DDS sample's check: the sample converted by the stream message's code.
template <class Out, class Msg>
std::variant<Out, Rejected> via_stream(const Msg& m, const ValidationLimits& lim) {
  auto copied = to_stream(m, lim);
  if (const auto* r = std::get_if<Rejected>(&copied)) return *r;
  return from_message(std::get<0>(copied), lim);
}

}  // namespace

std::variant<StampedMap, Rejected> from_message(const topics::OccupancyGrid& m,
                                                const ValidationLimits& lim) {
  const auto& info = m.info;
  if (!frame_ok(m.header.frame_id, lim.max_frame_id)) return Rejected{too_long_frame("map", lim)};
  if (info.width == 0 || info.height == 0 || info.width > lim.max_cells_per_side ||
      info.height > lim.max_cells_per_side) {
    return Rejected{"map: size " + std::to_string(info.width) + " x " +
                    std::to_string(info.height) + " outside 1.." +
                    std::to_string(lim.max_cells_per_side)};
  }
  const auto res = static_cast<double>(info.resolution);
  if (!std::isfinite(res) || res < lim.min_resolution_m || res > lim.max_resolution_m) {
    return Rejected{"map: resolution " + std::to_string(res) + " m outside [" +
                    std::to_string(lim.min_resolution_m) + ", " +
                    std::to_string(lim.max_resolution_m) + "]"};
  }
  const std::uint64_t cells = static_cast<std::uint64_t>(info.width) * info.height;
  if (m.data.size() != cells) {
    return Rejected{"map: data has " + std::to_string(m.data.size()) +
                    " cells, width x height = " + std::to_string(cells)};
  }
  if (!finite_point(info.origin.position, lim.max_abs_coordinate_m)) {
    return Rejected{"map: origin position not finite or beyond " +
                    std::to_string(lim.max_abs_coordinate_m) + " m"};
  }
  double yaw = 0.0;
  std::string why;
  if (!planar_yaw(info.origin.orientation, yaw, why)) return Rejected{"map: origin " + why};
  for (std::size_t i = 0; i < m.data.size(); ++i) {
    if (m.data[i] < -1 || m.data[i] > 100) {
      return Rejected{"map: cell " + std::to_string(i) + " = " + std::to_string(m.data[i]) +
                      ", expected -1 (unknown) or 0..100"};
    }
  }
  StampedMap out;
  out.stamp_s = m.header.stamp.seconds();
  out.frame_id = m.header.frame_id;
  out.map =
      grid::grid_from_cells(m.data, static_cast<int>(info.width), static_cast<int>(info.height),
                            res, {info.origin.position.x, info.origin.position.y, yaw});
  return out;
}

std::variant<StampedPose, Rejected> from_message(const topics::Odometry& m,
                                                 const ValidationLimits& lim) {
  if (!frame_ok(m.header.frame_id, lim.max_frame_id) ||
      !frame_ok(m.child_frame_id, lim.max_frame_id)) {
    return Rejected{"odometry: frame ids missing or too long"};
  }
  if (!finite_point(m.pose.pose.position, lim.max_abs_coordinate_m)) {
    return Rejected{"odometry: position not finite or out of bounds"};
  }
  double yaw = 0.0;
  std::string why;
  if (!planar_yaw(m.pose.pose.orientation, yaw, why)) return Rejected{"odometry: " + why};
  // Covariance rows/columns (x, y, z, roll, pitch, yaw): keep x, y, yaw.
  const int idx[3] = {0, 1, 5};
  StampedPose out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = m.pose.covariance[static_cast<std::size_t>(idx[r] * 6 + idx[c])];
      if (!std::isfinite(v)) return Rejected{"odometry: covariance not finite"};
      out.covariance(r, c) = v;
    }
  }
  for (int r = 0; r < 3; ++r) {
    if (out.covariance(r, r) < 0.0) return Rejected{"odometry: negative variance"};
  }
  out.stamp_s = m.header.stamp.seconds();
  out.frame_id = m.header.frame_id;
  out.child_frame_id = m.child_frame_id;
  out.pose = {m.pose.pose.position.x, m.pose.pose.position.y, yaw};
  return out;
}

std::variant<StampedObjects, Rejected> from_message(const topics::MovingObjects& m,
                                                    const ValidationLimits& lim) {
  if (!frame_ok(m.header.frame_id, lim.max_frame_id)) {
    return Rejected{"moving objects: header.frame_id missing or too long"};
  }
  if (m.objects.size() > lim.max_objects) {
    return Rejected{"moving objects: " + std::to_string(m.objects.size()) + " objects, at most " +
                    std::to_string(lim.max_objects)};
  }
  StampedObjects out;
  out.stamp_s = m.header.stamp.seconds();
  out.frame_id = m.header.frame_id;
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    const auto& o = m.objects[i];
    if (!finite_point(o.centroid, lim.max_abs_coordinate_m) ||
        !finite_point(o.min, lim.max_abs_coordinate_m) ||
        !finite_point(o.max, lim.max_abs_coordinate_m)) {
      return Rejected{"moving objects: object " + std::to_string(i) +
                      " not finite or out of bounds"};
    }
    if (o.min.x > o.max.x || o.min.y > o.max.y) {
      return Rejected{"moving objects: object " + std::to_string(i) + " has min > max"};
    }
    grid::MovingObject g;
    g.centroid = {o.centroid.x, o.centroid.y};
    g.min = {o.min.x, o.min.y};
    g.max = {o.max.x, o.max.y};
    g.points = static_cast<int>(std::min<std::uint32_t>(o.points, 1000000));
    out.objects.push_back(g);
  }
  return out;
}

std::variant<StampedMap, Rejected> from_message(const nav_msgs_msg_dds__OccupancyGrid_& m,
                                                const ValidationLimits& lim) {
  return via_stream<StampedMap>(m, lim);
}

std::variant<StampedPose, Rejected> from_message(const nav_msgs_msg_dds__Odometry_& m,
                                                 const ValidationLimits& lim) {
  return via_stream<StampedPose>(m, lim);
}

std::variant<StampedObjects, Rejected> from_message(const vergence_msgs_msg_dds__MovingObjects_& m,
                                                    const ValidationLimits& lim) {
  return via_stream<StampedObjects>(m, lim);
}

std::variant<topics::OccupancyGrid, Rejected> to_stream(const nav_msgs_msg_dds__OccupancyGrid_& m,
                                                        const ValidationLimits& lim) {
  if (!frame_ok(m.header.frame_id, lim.max_frame_id))
    return refused<topics::OccupancyGrid>(too_long_frame("map", lim));
  const auto& info = m.info;
  if (info.width > lim.max_cells_per_side || info.height > lim.max_cells_per_side) {
    return refused<topics::OccupancyGrid>("map: size " + std::to_string(info.width) + " x " +
                                          std::to_string(info.height) + " outside 1.." +
                                          std::to_string(lim.max_cells_per_side));
  }
  const std::uint64_t cells = static_cast<std::uint64_t>(info.width) * info.height;
  if (m.data._length != cells || (cells > 0 && m.data._buffer == nullptr)) {
    return refused<topics::OccupancyGrid>("map: data has " + std::to_string(m.data._length) +
                                          " cells, width x height = " + std::to_string(cells));
  }
  topics::OccupancyGrid out;
  out.header = {stream_time(m.header.stamp), m.header.frame_id};
  out.info.map_load_time = stream_time(info.map_load_time);
  out.info.resolution = info.resolution;
  out.info.width = info.width;
  out.info.height = info.height;
  out.info.origin = pose_of(info.origin);
  out.data.assign(m.data._buffer, m.data._buffer + cells);
  return out;
}

std::variant<topics::Odometry, Rejected> to_stream(const nav_msgs_msg_dds__Odometry_& m,
                                                   const ValidationLimits& lim) {
  if (!frame_ok(m.header.frame_id, lim.max_frame_id) ||
      !frame_ok(m.child_frame_id, lim.max_frame_id)) {
    return refused<topics::Odometry>("odometry: frame ids missing or too long");
  }
  topics::Odometry out;
  out.header = {stream_time(m.header.stamp), m.header.frame_id};
  out.child_frame_id = m.child_frame_id;
  out.pose.pose = pose_of(m.pose.pose);
  std::copy(std::begin(m.pose.covariance), std::end(m.pose.covariance),
            out.pose.covariance.begin());
  const auto& tw = m.twist.twist;
  out.twist.twist = {{tw.linear.x, tw.linear.y, tw.linear.z},
                     {tw.angular.x, tw.angular.y, tw.angular.z}};
  std::copy(std::begin(m.twist.covariance), std::end(m.twist.covariance),
            out.twist.covariance.begin());
  return out;
}

std::variant<topics::MovingObjects, Rejected> to_stream(
    const vergence_msgs_msg_dds__MovingObjects_& m, const ValidationLimits& lim) {
  if (!frame_ok(m.header.frame_id, lim.max_frame_id))
    return refused<topics::MovingObjects>("moving objects: header.frame_id missing or too long");
  if (m.objects._length > lim.max_objects) {
    return refused<topics::MovingObjects>("moving objects: " + std::to_string(m.objects._length) +
                                          " objects, at most " + std::to_string(lim.max_objects));
  }
  if (m.objects._length > 0 && m.objects._buffer == nullptr) {
    return refused<topics::MovingObjects>("moving objects: no data for " +
                                          std::to_string(m.objects._length) + " objects");
  }
  topics::MovingObjects out;
  out.header = {stream_time(m.header.stamp), m.header.frame_id};
  for (std::uint32_t i = 0; i < m.objects._length; ++i) {
    const auto& o = m.objects._buffer[i];
    out.objects.push_back({point(o.centroid), point(o.min), point(o.max), o.points});
  }
  return out;
}

void to_message(const grid::OccupancyGrid& map, double stamp_s, const std::string& frame_id,
                OccupancyGridMessage& out) {
  out.frame_id = frame_id;
  out.cells = grid::cells_from_grid(map);
  out.msg = {};
  out.msg.header.stamp = time_of(stamp_s);
  out.msg.header.frame_id = out.frame_id.data();
  out.msg.info.map_load_time = time_of(stamp_s);
  out.msg.info.resolution = static_cast<float>(map.resolution_m());
  out.msg.info.width = static_cast<std::uint32_t>(map.width());
  out.msg.info.height = static_cast<std::uint32_t>(map.height());
  out.msg.info.origin.position = {map.origin().x, map.origin().y, 0.0};
  out.msg.info.origin.orientation = quaternion_of(map.origin().theta);
  out.msg.data._length = static_cast<std::uint32_t>(out.cells.size());
  out.msg.data._maximum = out.msg.data._length;
  out.msg.data._buffer = out.cells.data();
  out.msg.data._release = false;
}

void to_message(const grid::Pose2& pose, const Eigen::Matrix3d& cov, double stamp_s,
                const std::string& frame_id, const std::string& child_frame_id,
                OdometryMessage& out) {
  out.frame_id = frame_id;
  out.child_frame_id = child_frame_id;
  out.msg = {};
  out.msg.header.stamp = time_of(stamp_s);
  out.msg.header.frame_id = out.frame_id.data();
  out.msg.child_frame_id = out.child_frame_id.data();
  out.msg.pose.pose.position = {pose.x, pose.y, 0.0};
  out.msg.pose.pose.orientation = quaternion_of(pose.theta);
  const int idx[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      out.msg.pose.covariance[idx[r] * 6 + idx[c]] = cov(r, c);
  }
}

void to_message(const std::vector<grid::MovingObject>& objects, double stamp_s,
                const std::string& frame_id, MovingObjectsMessage& out) {
  out.frame_id = frame_id;
  out.objects.clear();
  for (const auto& o : objects) {
    vergence_msgs_msg_dds__MovingObject_ m{};
    m.centroid = {o.centroid.x(), o.centroid.y(), 0.0};
    m.min = {o.min.x(), o.min.y(), 0.0};
    m.max = {o.max.x(), o.max.y(), 0.0};
    m.points = static_cast<std::uint32_t>(std::max(0, o.points));
    out.objects.push_back(m);
  }
  out.msg = {};
  out.msg.header.stamp = time_of(stamp_s);
  out.msg.header.frame_id = out.frame_id.data();
  out.msg.objects._length = static_cast<std::uint32_t>(out.objects.size());
  out.msg.objects._maximum = out.msg.objects._length;
  out.msg.objects._buffer = out.objects.data();
  out.msg.objects._release = false;
}

}  // namespace vergence::coop
