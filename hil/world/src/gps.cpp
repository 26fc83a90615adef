#include "vergence/world/gps.hpp"

#include <cmath>

namespace vergence::world {

GpsReceiver::GpsReceiver(GpsOptions options) : options_(options), rng_(options.seed) {}

SimGpsFix GpsReceiver::fix(double t_s, double true_x_m, double true_z_m) {
  if (!started_) {
    bias_x_ = rng_.gaussian(options_.bias_sigma_m);
    bias_z_ = rng_.gaussian(options_.bias_sigma_m);
    started_ = true;
  } else {
    // Exact discretisation of db/dt = -b/tau + w for a step dt.
    const double dt = std::max(0.0, t_s - last_t_s_);
    const double a = std::exp(-dt / options_.bias_time_constant_s);
    const double q = options_.bias_sigma_m * std::sqrt(std::max(0.0, 1.0 - a * a));
    bias_x_ = a * bias_x_ + rng_.gaussian(q);
    bias_z_ = a * bias_z_ + rng_.gaussian(q);
  }
  last_t_s_ = t_s;
  SimGpsFix f;
  f.time_s = t_s;
  f.x_m = true_x_m + bias_x_m() + rng_.gaussian(options_.noise_sigma_m);
  f.z_m = true_z_m + bias_z_m() + rng_.gaussian(options_.noise_sigma_m);
  f.sigma_m = std::hypot(options_.noise_sigma_m, options_.bias_sigma_m);
  return f;
}

}  // namespace vergence::world
