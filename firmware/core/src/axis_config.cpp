#include "vergence/fw/axis_config.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::fw {
namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kQ16 = 65536.0;
constexpr double kQ31 = 2147483648.0;
constexpr double kQ32 = 4294967296.0;

std::int32_t to_i32_sat(double x) {
  if (!(x == x)) return 0;
  if (x >= 2147483647.0) return kQ31Max;
  if (x <= -2147483647.0) return -kQ31Max;
  return static_cast<std::int32_t>(std::lround(x));
}
std::int64_t to_i64(double x) {
  return static_cast<std::int64_t>(std::llround(x));
}
}  // namespace

double AxisConfig::counts_per_rad() const {
  return counts_per_rev * gear_ratio / kTwoPi;
}

MotionLimits AxisConfig::limits_counts() const {
  const double k = counts_per_rad();
  return MotionLimits{max_velocity_rad_s * k, max_accel_rad_s2 * k};
}

AxisTuning derive_tuning(const AxisConfig& c, double servo_hz) {
  AxisTuning t;
  const double dt = 1.0 / servo_hz;
  const double k = c.counts_per_rad();  // counts per rad
  // rad/s from Q16 counts/tick: v_q16 / 2^16 · servo_hz / k.
  const double rad_s_per_vq16 = servo_hz / (k * kQ16);
  t.fitted = c.fitted;
  t.kind = c.kind;
  t.direction = c.direction < 0 ? -1 : 1;
  // An axis that is not fitted gets a limit no 16-bit difference exceeds: its unconnected
  // input cannot fault it (Axis::tick does not test `fitted`).
  t.encoder_jump_counts = c.fitted ? to_i32_sat(c.encoder_jump_counts) : kEncoderJumpNever;
  // Tracking observer (type-2 PLL, critically damped): kp = 2ω, ki = ω² (ODrive's estimator).
  const double w = kTwoPi * c.observer_bandwidth_hz;
  t.observer_kp = Gain::from_double(2.0 * w * dt);
  t.observer_ki = Gain::from_double(w * w * dt * dt);
  t.position_kp = Gain::from_double(c.position_kp * dt);
  t.velocity_kp = Gain::from_double(c.velocity_kp * rad_s_per_vq16 * kQ31);
  // Integral of the velocity error over one tick: ki · (rad/s) · dt.
  t.velocity_ki = Gain::from_double(c.velocity_ki * rad_s_per_vq16 * dt * kQ31);
  t.velocity_ff = Gain::from_double(c.velocity_ff * rad_s_per_vq16 * kQ31);
  // rad/s² from Q24 counts/tick²: a_q24 / 2^24 · servo_hz² / k.
  t.accel_ff = Gain::from_double(c.accel_ff * servo_hz * servo_hz / (k * 16777216.0) * kQ31);
  t.feed_forward = !t.velocity_ff.is_zero() || !t.accel_ff.is_zero();
  t.integrator_limit_q31 = to_i32_sat(c.integrator_limit * kQ31);
  t.effort_limit_q31 = std::min(to_i32_sat(c.effort_limit * kQ31), kEffortLimitMaxQ31);
  t.effort_timeout_ticks = static_cast<std::uint32_t>(std::lround(c.effort_timeout_s * servo_hz));
  t.velocity_command_limit_q16 = to_i32_sat(1.5 * c.max_velocity_rad_s * k * dt * kQ16);
  t.following_error_q16 = to_i32_sat(c.following_error_rad * k * kQ16);
  t.quick_stop_decel_q32 =
      std::max<std::int64_t>(1, to_i64(c.quick_stop_decel_rad_s2 * k * dt * dt * kQ32));
  t.ramp_accel_q32 = std::max<std::int64_t>(1, to_i64(c.max_accel_rad_s2 * k * dt * dt * kQ32));
  // A stop from the maximum velocity takes v/a; allow twice that plus 50 ms.
  t.stop_timeout_margin_ticks = static_cast<std::uint32_t>(
      std::lround((2.0 * c.max_velocity_rad_s / c.quick_stop_decel_rad_s2 + 0.05) * servo_hz));
  t.homing_method = c.homing_method;
  t.homing_velocity_q32 =
      to_i64((c.homing_direction < 0 ? -1.0 : 1.0) * c.homing_speed_rad_s * k * dt * kQ32);
  t.homing_offset_counts = to_i64(c.homing_offset_rad * k);
  t.homing_max_travel_counts = to_i64(c.homing_max_travel_rad * k);
  return t;
}

}  // namespace vergence::fw
