// A geometry_msgs/Transform as the Eigen isometry it stands for, for tests that compose /tf.
#pragma once

#include <Eigen/Geometry>

#include "vergence/topics/ros_messages.hpp"

namespace vergence::testing {

inline Eigen::Isometry3d isometry(const topics::Transform& t) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translate(Eigen::Vector3d{t.translation.x, t.translation.y, t.translation.z});
  m.rotate(Eigen::Quaterniond{t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z});
  return m;
}

}  // namespace vergence::testing
