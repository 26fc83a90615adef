#include "vergence/plant/vehicle.hpp"

#include <cmath>
#include <numbers>

namespace vergence::plant {

namespace {

// sin(x)/x, accurate near 0.
double sinc(double x) {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a;
}

}  // namespace

VehiclePose integrate_arc(const VehiclePose& pose, double distance_m, double heading_change_rad) {
  // The chord of an arc of length d turning by Δφ has length d·sinc(Δφ/2) and points along
  // the mean heading φ + Δφ/2; forward is (x, z) = (sin φ, cos φ).
  const double chord = distance_m * sinc(0.5 * heading_change_rad);
  const double mid = pose.heading_rad + 0.5 * heading_change_rad;
  VehiclePose out;
  out.x_m = pose.x_m + chord * std::sin(mid);
  out.z_m = pose.z_m + chord * std::cos(mid);
  out.heading_rad = wrap_pi(pose.heading_rad + heading_change_rad);
  return out;
}

Vehicle::Vehicle(const VehicleParams& params, std::uint64_t seed)
    : params_(params), rng_(Rng::derive_seed(seed, 0)), pose_(params.initial_pose) {}

void Vehicle::advance(double steering_rad, double wheel_delta_rad) {
  const double rim_m = params_.wheel_radius_m * wheel_delta_rad;
  rolled_m_ += rim_m;
  // The rear axle's travel and the heading change per unit of it (curvature tan(s)/L).
  double axle_m = rim_m;
  if (params_.kinematics == VehicleKinematics::tricycle) axle_m = rim_m * std::cos(steering_rad);
  // Longitudinal slip changes how far the axle really goes; the heading then turns with the
  // true distance (the geometry of the steered wheel), plus the lateral slip's random part.
  const auto& slip = params_.slip;
  double heading_noise = 0.0;
  if (axle_m != 0.0) {
    const double root = std::sqrt(std::abs(axle_m));
    double true_m = axle_m * (1.0 + slip.longitudinal_bias);
    if (slip.longitudinal_sigma_sqrt_m > 0.0) {
      true_m += slip.longitudinal_sigma_sqrt_m * root * rng_.normal();
    }
    if (slip.heading_sigma_rad_per_sqrt_m > 0.0) {
      heading_noise = slip.heading_sigma_rad_per_sqrt_m * root * rng_.normal();
    }
    axle_m = true_m;
  }
  const double heading_change =
      axle_m * std::tan(steering_rad) / params_.wheelbase_m + heading_noise;
  pose_ = integrate_arc(pose_, axle_m, heading_change);
  distance_m_ += axle_m;
}

}  // namespace vergence::plant
