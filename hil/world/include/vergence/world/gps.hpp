// A GPS receiver degraded the way Li & Nashashibi (ICARCV 2012) degrade their RTK-GPS: a bias
// (a constant offset, as the paper adds, plus a slowly varying first-order Gauss-Markov part, per
// axis) and white noise on each fix. Fixes are in W's ground plane (x, z).
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace vergence::world {

struct GpsOptions {
  double noise_sigma_m = 0.5;    // white noise per axis
  double bias_offset_x_m = 0.0;  // constant part of the bias (the paper: e.g. 8 m, 6 m)
  double bias_offset_z_m = 0.0;
  double bias_sigma_m = 1.0;           // steady-state SD of the bias per axis
  double bias_time_constant_s = 60.0;  // correlation time of the bias
  std::uint64_t seed = 3;
};

struct SimGpsFix {
  double time_s = 0.0;
  double x_m = 0.0;
  double z_m = 0.0;
  double sigma_m = 0.0;  // stated SD: sqrt(noise^2 + bias_sigma^2) per axis (the receiver
                         // does not know its constant offset)
};

class GpsReceiver {
 public:
  explicit GpsReceiver(GpsOptions options = {});
  // A fix at time t_s (non-decreasing between calls) of the true ground position.
  SimGpsFix fix(double t_s, double true_x_m, double true_z_m);
  // The bias of the last fix, constant offset included.
  double bias_x_m() const { return options_.bias_offset_x_m + bias_x_; }
  double bias_z_m() const { return options_.bias_offset_z_m + bias_z_; }

 private:
  GpsOptions options_;
  cv::RNG rng_;
  double bias_x_ = 0.0;
  double bias_z_ = 0.0;
  double last_t_s_ = 0.0;
  bool started_ = false;
};

}  // namespace vergence::world
