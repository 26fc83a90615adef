#include "vergence/coop/vehicle_topics.hpp"

#include <cmath>
#include <limits>

#include "vergence/grid/map_io.hpp"
#include "vergence/topics/convert.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::coop {
namespace {

topics::Pose planar(const grid::Pose2& p) {
  return topics::planar_pose(p.x, p.y, p.theta);
}

topics::Transform transform(const grid::Pose2& p) {
  return topics::planar_transform(p.x, p.y, p.theta);
}

}  // namespace

topics::Pose2D pose2d(const grid::Pose2& p) {
  return {p.x, p.y, p.theta};
}

grid::Pose2 from_pose2d(const topics::Pose2D& p) {
  return {p.x, p.y, p.theta};
}

VehicleNames::VehicleNames(const std::string& name)
    : scan{"/" + name + "/scan"},
      local_pose{"/" + name + "/local_pose"},
      global_pose{"/" + name + "/global_pose"},
      local_map{"/" + name + "/local_map"},
      moving_objects{"/" + name + "/moving_objects"},
      step{"/" + name + "/step"},
      merge{"/" + name + "/merge"},
      received_map{"/" + name + "/received_map"},
      merged_map{"/" + name + "/merged_map"},
      summary{"/" + name + "/summary"},
      input{"/" + name + "/input"},
      peer_exchange{"/" + name + "/peer_exchange"},
      odom{"/" + name + "/odom"},
      gps_fix{"/" + name + "/gps/fix"},
      local_map_frame{name + "/local_map"},
      odom_frame{name + "/odom"},
      base_frame{name + "/base_link"},
      laser_frame{name + "/laser"} {}

topics::OccupancyGrid occupancy_message(const grid::OccupancyGrid& map, const topics::Time& stamp,
                                        const std::string& frame) {
  topics::OccupancyGrid m;
  m.header = {stamp, frame};
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(map.resolution_m());
  m.info.width = static_cast<std::uint32_t>(map.width());
  m.info.height = static_cast<std::uint32_t>(map.height());
  m.info.origin = planar(map.origin());
  m.data = grid::cells_from_grid(map);
  return m;
}

grid::Pose2 grid_origin(const topics::OccupancyGrid& m) {
  return {m.info.origin.position.x, m.info.origin.position.y,
          topics::yaw_of(m.info.origin.orientation)};
}

grid::OccupancyGrid grid_of(const topics::OccupancyGrid& m, double resolution_m) {
  return grid::grid_from_cells(m.data, static_cast<int>(m.info.width),
                               static_cast<int>(m.info.height), resolution_m, grid_origin(m));
}

void save_map_files(const topics::OccupancyGrid& m, const std::filesystem::path& yaml_path,
                    double resolution_m) {
  grid::save_cells(m.data, static_cast<int>(m.info.width), static_cast<int>(m.info.height),
                   resolution_m, grid_origin(m), yaml_path);
}

void save_map_files(const topics::OccupancyGrid& m, const std::filesystem::path& yaml_path) {
  save_map_files(m, yaml_path, static_cast<double>(m.info.resolution));
}

topics::LaserScan scan_message(const vision::LaserScan& scan, const std::string& frame) {
  topics::LaserScan m;
  m.header = {topics::Time::from_seconds(scan.time_s), frame};
  m.angle_min = static_cast<float>(scan.angle_min_rad);
  m.angle_increment = static_cast<float>(scan.angle_increment_rad);
  const std::size_t n = scan.ranges_m.size();
  m.angle_max = static_cast<float>(scan.angle_min_rad + scan.angle_increment_rad *
                                                            static_cast<double>(n > 0 ? n - 1 : 0));
  m.range_min = 0.0F;
  m.range_max = static_cast<float>(scan.max_range_m);
  m.ranges.reserve(n);
  for (const float r : scan.ranges_m)
    m.ranges.push_back(std::isfinite(r) && r > 0.0F && r < m.range_max
                           ? r
                           : std::numeric_limits<float>::infinity());
  return m;
}

topics::PoseWithCovarianceStamped planar_pose_message(const grid::Pose2& pose,
                                                      const Eigen::Matrix3d& c,
                                                      const topics::Time& stamp,
                                                      const std::string& frame) {
  topics::PoseWithCovarianceStamped m;
  m.header = {stamp, frame};
  m.pose.pose = planar(pose);
  topics::Covariance3 xy_theta{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      xy_theta[i * 3 + j] = c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  m.pose.covariance = topics::planar_covariance(xy_theta);
  return m;
}

topics::MarkerArray object_markers(const std::vector<grid::MovingObject>& own,
                                   const std::vector<grid::MovingObject>& fused,
                                   const topics::Time& stamp, const std::string& frame) {
  topics::MarkerArray out;
  topics::Marker clear;
  clear.header = {stamp, frame};
  clear.action = topics::Marker::kDeleteAll;
  out.markers.push_back(std::move(clear));
  const auto boxes = [&](const std::vector<grid::MovingObject>& objects, const char* ns) {
    std::int32_t id = 0;
    for (const grid::MovingObject& o : objects) {
      topics::Marker m;
      m.header = {stamp, frame};
      m.ns = ns;
      m.id = id++;
      m.type = topics::Marker::kCube;
      const Eigen::Vector2d centre = 0.5 * (o.min + o.max);
      m.pose.position = {centre.x(), centre.y(), 0.5};
      m.scale = {std::max(o.max.x() - o.min.x(), 0.1), std::max(o.max.y() - o.min.y(), 0.1), 1.0};
      const bool both = (o.sources & ~1U) != 0U && (o.sources & 1U) != 0U;
      m.color = both ? topics::ColorRGBA{1.0F, 0.5F, 0.0F, 0.7F}
                     : topics::ColorRGBA{0.9F, 0.1F, 0.1F, 0.6F};
      out.markers.push_back(std::move(m));
    }
  };
  boxes(own, "own");
  boxes(fused, "fused");
  return out;
}

topics::TFMessage vehicle_transforms(const VehicleNames& names, const grid::Pose2& map_in_global,
                                     const grid::Pose2& pose, const grid::Pose2& odometry,
                                     const topics::Time& stamp) {
  const auto link = [&stamp](const std::string& parent, const std::string& child,
                             const grid::Pose2& p) {
    topics::TransformStamped t;
    t.header = {stamp, parent};
    t.child_frame_id = child;
    t.transform = transform(p);
    return t;
  };
  topics::TFMessage tf;
  tf.transforms = {link(std::string{topics::frame::kMap}, names.local_map_frame, map_in_global),
                   link(names.local_map_frame, names.odom_frame, pose.compose(odometry.inverse())),
                   link(names.odom_frame, names.base_frame, odometry)};
  return tf;
}

topics::Odometry vehicle_odometry_message(const VehicleNames& names, const grid::Pose2& odometry,
                                          const grid::Pose2& increment, double dt_s,
                                          const topics::Time& stamp) {
  topics::Odometry m;
  m.header = {stamp, names.odom_frame};
  m.child_frame_id = names.base_frame;
  m.pose.pose = planar(odometry);
  if (dt_s > 0.0) {
    m.twist.twist.linear.x = increment.x / dt_s;
    m.twist.twist.linear.y = increment.y / dt_s;
    m.twist.twist.angular.z = increment.theta / dt_s;
  }
  return m;
}

topics::NavSatFix gps_fix_message(const Eigen::Vector2d& east_north_m, double sigma_m,
                                  const grid::LocalTangentPlane& plane, const topics::Time& stamp,
                                  const std::string& frame) {
  topics::NavSatFix m;
  m.header = {stamp, frame};
  m.status.status = topics::NavSatStatus::kStatusFix;
  m.status.service = topics::NavSatStatus::kServiceGps;
  const grid::GeoPoint p = plane.to_geodetic({east_north_m.x(), east_north_m.y(), 0.0});
  m.latitude = p.latitude_deg;
  m.longitude = p.longitude_deg;
  m.altitude = p.altitude_m;
  const double variance = sigma_m * sigma_m;
  m.position_covariance = {variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance};
  m.position_covariance_type = topics::NavSatFix::kCovarianceDiagonalKnown;
  return m;
}

Eigen::Vector2d fix_east_north(const topics::NavSatFix& fix, const grid::LocalTangentPlane& plane) {
  const Eigen::Vector3d enu = plane.to_enu({fix.latitude, fix.longitude, fix.altitude});
  return enu.head<2>();
}

}  // namespace vergence::coop
