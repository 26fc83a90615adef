#include "vergence/topics/convert.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "vergence/topics/names.hpp"

namespace vergence::topics {
namespace {

// Index of W's axis (x, y, z) that each ROS axis (X, Y, Z) takes.
constexpr std::size_t kFromW[3] = {2, 0, 1};

// A 2D rigid transform (x, z, φ) composition in W's ground plane: a ∘ b.
common::GroundPose compose(const common::GroundPose& a, const common::GroundPose& b) {
  const double c = std::cos(a.phi_rad), s = std::sin(a.phi_rad);
  // Heading φ turns +z towards +x: a forward step (0, dz) moves by (dz sin φ, dz cos φ).
  return {a.x_m + c * b.x_m + s * b.z_m, a.z_m - s * b.x_m + c * b.z_m, a.phi_rad + b.phi_rad};
}

common::GroundPose inverse(const common::GroundPose& a) {
  const double c = std::cos(a.phi_rad), s = std::sin(a.phi_rad);
  return {-(c * a.x_m - s * a.z_m), -(s * a.x_m + c * a.z_m), -a.phi_rad};
}

Transform ros_transform(const common::GroundPose& p) {
  return planar_transform(p.z_m, p.x_m, p.phi_rad);
}

}  // namespace

GroundPose to_message(const common::GroundPose& p) {
  return {p.x_m, p.z_m, p.phi_rad};
}

common::GroundPose from_message(const GroundPose& p) {
  return {p.x_m, p.z_m, p.phi_rad};
}

Point ros_point(double x_w, double y_w, double z_w) {
  return {z_w, x_w, y_w};
}

Point ros_point(const Point& w) {
  return ros_point(w.x, w.y, w.z);
}

Quaternion yaw_quaternion(double yaw_rad) {
  return {0.0, 0.0, std::sin(yaw_rad / 2.0), std::cos(yaw_rad / 2.0)};
}

double yaw_of(const Quaternion& q) {
  return 2.0 * std::atan2(q.z, q.w);
}

Pose planar_pose(double x, double y, double yaw_rad) {
  return {{x, y, 0.0}, yaw_quaternion(yaw_rad)};
}

Transform planar_transform(double x, double y, double yaw_rad) {
  return {{x, y, 0.0}, yaw_quaternion(yaw_rad)};
}

Covariance6 planar_covariance(const Covariance3& c) {
  // (x, y, yaw) → indices in (X, Y, Z, roll, pitch, yaw): 0, 1, 5.
  constexpr std::size_t kTo[3] = {0, 1, 5};
  Covariance6 out{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      out[kTo[i] * 6 + kTo[j]] = c[i * 3 + j];
  return out;
}

Pose ros_pose(const GroundPose& p) {
  return planar_pose(p.z_m, p.x_m, p.phi_rad);
}

Covariance6 ros_pose_covariance(const Covariance3& c) {
  // (x, z, φ) in W is (Y, X, yaw) in ROS: swap the first two rows and columns.
  constexpr std::size_t kFrom[3] = {1, 0, 2};
  Covariance3 ros{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      ros[i * 3 + j] = c[kFrom[i] * 3 + kFrom[j]];
  return planar_covariance(ros);
}

Covariance3 ros_point_covariance(const Covariance3& w) {
  Covariance3 out{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      out[i * 3 + j] = w[kFromW[i] * 3 + kFromW[j]];
  return out;
}

PoseWithCovarianceStamped pose_message(const ActiveStep& step) {
  PoseWithCovarianceStamped m;
  m.header.stamp = step.header.stamp;
  m.header.frame_id = frame::kMap;
  m.pose.pose = ros_pose(step.estimate);
  m.pose.covariance = ros_pose_covariance(step.pose_covariance);
  return m;
}

TFMessage ground_transforms(const Time& stamp, const common::GroundPose& estimate,
                            const common::GroundPose& odometry) {
  TFMessage tf;
  TransformStamped map_odom;
  map_odom.header.stamp = stamp;
  map_odom.header.frame_id = frame::kMap;
  map_odom.child_frame_id = frame::kOdom;
  map_odom.transform = ros_transform(compose(estimate, inverse(odometry)));
  TransformStamped odom_base;
  odom_base.header.stamp = stamp;
  odom_base.header.frame_id = frame::kOdom;
  odom_base.child_frame_id = frame::kBaseLink;
  odom_base.transform = ros_transform(odometry);
  tf.transforms = {std::move(map_odom), std::move(odom_base)};
  return tf;
}

Odometry odometry_message(const Time& stamp, const common::GroundPose& odometry, double speed_mps,
                          double yaw_rate_rad_s) {
  Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = frame::kOdom;
  m.child_frame_id = frame::kBaseLink;
  m.pose.pose = ros_pose(to_message(odometry));
  m.twist.twist.linear.x = speed_mps;
  m.twist.twist.angular.z = yaw_rate_rad_s;
  return m;
}

MarkerArray landmark_markers(const FeatureMap& map, std::optional<std::uint32_t> fixated) {
  MarkerArray out;
  Marker clear;
  clear.header.stamp = map.header.stamp;
  clear.header.frame_id = frame::kMap;
  clear.action = Marker::kDeleteAll;
  out.markers.push_back(std::move(clear));
  for (const Feature& f : map.features) {
    const bool is_fixated = fixated && *fixated == f.id;
    Marker m;
    m.header.stamp = map.header.stamp;
    m.header.frame_id = frame::kMap;
    m.ns = "features";
    m.id = static_cast<std::int32_t>(f.id);
    m.type = Marker::kSphere;
    m.pose.position = ros_point(f.position);
    // The 3σ ellipsoid: axes along the covariance's eigenvectors, full lengths 2·3·√λ.
    const Covariance3 c = ros_point_covariance(f.covariance);
    const Eigen::Matrix3d p =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.data());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig{p};
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);  // a rotation, not a reflection
    const Eigen::Quaterniond q{axes};
    m.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
    const Eigen::Vector3d l = eig.eigenvalues().cwiseMax(0.0);
    constexpr double kMinExtentM = 0.01;  // keep a certain feature visible
    m.scale = {std::max(6.0 * std::sqrt(l[0]), kMinExtentM),
               std::max(6.0 * std::sqrt(l[1]), kMinExtentM),
               std::max(6.0 * std::sqrt(l[2]), kMinExtentM)};
    m.color = is_fixated              ? ColorRGBA{1.0F, 0.35F, 0.0F, 0.8F}
              : f.kind == "estimated" ? ColorRGBA{0.1F, 0.45F, 0.9F, 0.6F}
                                      : ColorRGBA{0.2F, 0.7F, 0.2F, 0.6F};
    Marker text = m;
    out.markers.push_back(std::move(m));
    text.ns = "labels";
    text.type = Marker::kTextViewFacing;
    text.pose.orientation = {};
    text.pose.position.z += 0.15;
    text.scale = {0.0, 0.0, 0.12};  // text: only z, the height of a capital letter
    text.color = {1.0F, 1.0F, 1.0F, 1.0F};
    text.text = f.label.empty() ? "#" + std::to_string(f.id) : f.label;
    out.markers.push_back(std::move(text));
  }
  return out;
}

}  // namespace vergence::topics
