// A rigid transform of the plane in the ROS 2D frame (X forward, Y left, θ counter-clockwise).
// Pose2{x, y, theta} maps a point p expressed in a child frame into the parent frame:
//   p_parent = R(theta) p_child + (x, y).
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "vergence/common/angles.hpp"

namespace vergence::grid {

// The wrap to (−π, π] of every host library (vergence/common/angles.hpp).
using common::wrap_angle;

struct Pose2 {
  double x = 0.0;      // m
  double y = 0.0;      // m
  double theta = 0.0;  // rad, counter-clockwise

  Eigen::Vector2d translation() const { return {x, y}; }

  // p_parent = R(theta) p + t.
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    return {c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y};
  }

  // (this ∘ other): first `other`, then `this`.
  Pose2 compose(const Pose2& other) const {
    const Eigen::Vector2d t = apply(other.translation());
    return {t.x(), t.y(), wrap_angle(theta + other.theta)};
  }

  Pose2 inverse() const {
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    return {-(c * x + s * y), s * x - c * y, wrap_angle(-theta)};
  }

  // The transform from `this` to `other`, both expressed in the same parent: this⁻¹ ∘ other.
  Pose2 between(const Pose2& other) const { return inverse().compose(other); }
};

}  // namespace vergence::grid
