#include "vergence/fw/odometry.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::fw {
namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kPi = 3.14159265358979323846264338327950;
}  // namespace

void Odometry::configure(const OdometryConfig& config, const AxisConfig& drive,
                         const AxisConfig& steering) {
  meters_per_count_ = config.wheel_radius_m / drive.counts_per_rad();
  steering_to_bam_ = Gain::from_double(4294967296.0 / (kTwoPi * steering.counts_per_rad()));
  const double max_steer = std::min(config.max_steering_rad, kPi / 3.0);
  max_steering_bam_ = static_cast<std::int64_t>(max_steer / kTwoPi * 4294967296.0);
  // dφ [turn] = Δ·m_per_count·tan(s)/L / 2π; in 2^-56 turn per count, from tan in Q30.
  curvature_per_tan_ = Gain::from_double(meters_per_count_ / config.wheelbase_m / kTwoPi *
                                         72057594037927936.0 / 1073741824.0);
  last_steering_counts_ = 0;
  update_curvature(0);
}

OdometryPose Odometry::to_pose(const OdometryState& s) const {
  OdometryPose p;
  p.x_m = static_cast<double>(s.x_q31) / 2147483648.0 * meters_per_count_;
  p.z_m = static_cast<double>(s.z_q31) / 2147483648.0 * meters_per_count_;
  p.heading_rad =
      static_cast<double>(static_cast<std::int64_t>(s.heading)) / 18446744073709551616.0 * kTwoPi;
  p.distance_m = static_cast<double>(s.wheel_counts) * meters_per_count_;
  return p;
}

}  // namespace vergence::fw
