// Per-axis configuration in physical units, and the fixed-point constants the servo tick uses,
// derived from it in the main loop (derive_tuning).
//
// Units: joint angles in rad (the drive "joint" is the wheel), velocities rad/s, accelerations
// rad/s², effort as a duty fraction (1.0 = full PWM). Position inside the core is in encoder
// counts (after the direction sign), so counts_per_rad = counts_per_rev · gear_ratio / 2π.
#pragma once

#include <cstdint>

#include "vergence/fw/fixed.hpp"
#include "vergence/fw/trajectory.hpp"

namespace vergence::fw {

/// What the axis controls.
enum class AxisKind : std::uint8_t {
  position = 0,  ///< position servo following planned profiles (head axes, steering)
  velocity = 1,  ///< velocity servo with an acceleration ramp (drive wheel)
};

/// How an axis finds its zero.
enum class HomingMethod : std::uint8_t {
  none = 0,            ///< no search: the current position becomes homing_offset
  index_pulse = 1,     ///< move until the encoder index pulse
  limit_negative = 2,  ///< move until the negative limit switch
  limit_positive = 3,  ///< move until the positive limit switch
};

/// One axis, physical units. Defaults describe a plausible head axis: 2048-line encoder
/// (8192 counts/rev in quadrature) on a 20:1 gearbox.
struct AxisConfig {
  AxisKind kind = AxisKind::position;
  bool fitted = true;                    ///< false: the axis stays disabled whatever is asked
  double counts_per_rev = 8192;          ///< encoder counts per motor revolution (quadrature)
  double gear_ratio = 20;                ///< motor revolutions per joint revolution
  int direction = 1;                     ///< +1: positive joint motion counts up; -1: reversed
  double soft_min_rad = -1.5;            ///< targets below are refused
  double soft_max_rad = 1.5;             ///< targets above are refused
  double max_velocity_rad_s = 8;         ///< planner and velocity-command limit
  double max_accel_rad_s2 = 150;         ///< planner limit
  double quick_stop_decel_rad_s2 = 300;  ///< deceleration of quick stops and fault stops
  double following_error_rad = 0.05;     ///< following-error fault threshold
  double effort_limit = 0.9;             ///< |duty| ceiling (fraction of full PWM)
  double effort_timeout_s = 0.5;         ///< duty at the ceiling this long -> fault
  double encoder_jump_counts = 2000;  ///< counts in one tick above which the encoder is implausible
  // Cascaded loop gains.
  double position_kp = 60;             ///< 1/s: velocity command per position error
  double velocity_kp = 0.05;           ///< duty per rad/s of velocity error
  double velocity_ki = 2.0;            ///< duty per rad of integrated velocity error
  double integrator_limit = 0.5;       ///< |integrator| ceiling (duty fraction)
  double velocity_ff = 0.0;            ///< duty per rad/s of reference velocity (back-EMF)
  double accel_ff = 0.0;               ///< duty per rad/s² of reference acceleration (inertia)
  double observer_bandwidth_hz = 300;  ///< tracking-observer (PLL) bandwidth
  // Homing.
  HomingMethod homing_method = HomingMethod::none;
  int homing_direction = -1;           ///< search direction, ±1
  double homing_speed_rad_s = 0.3;     ///< search speed
  double homing_offset_rad = 0.0;      ///< joint position assigned at the homing event
  double homing_max_travel_rad = 7.0;  ///< search distance before homing_failed

  double counts_per_rad() const;
  MotionLimits limits_counts() const;  ///< planner limits in counts, counts/s, counts/s²
};

/// Fixed-point constants of one axis for the servo tick at a given rate. Position in counts;
/// velocities in counts/tick (Q16 in int32, or Q32.32 in int64); duty in Q1.31.
/// The largest effort (Q31) the loop may output: its Q15 duty, rounded (round_shift16), is
/// kPwmDutyFullScale, so the tick writes the duty without clamping it again. It is 1 - 2^-16
/// of full scale (derive_tuning caps the effort limit there).
inline constexpr std::int32_t kEffortLimitMaxQ31 = 0x7fff7fff;
/// An encoder-jump limit no difference of two 16-bit counter readings exceeds (|Δ| <= 32768).
inline constexpr std::int32_t kEncoderJumpNever = 32768;

struct AxisTuning {
  bool fitted = false;
  AxisKind kind = AxisKind::position;
  std::int32_t direction = 1;
  std::int32_t encoder_jump_counts = 0;  ///< kEncoderJumpNever for an axis not fitted
  Gain observer_kp;  ///< Q16 counts error -> Q16 counts position correction (2ω·dt)
  Gain observer_ki;  ///< Q16 counts error -> Q16 counts/tick velocity correction (ω²·dt²)
  Gain position_kp;  ///< Q16 counts -> Q16 counts/tick
  Gain velocity_kp;  ///< Q16 counts/tick -> Q31 duty
  Gain velocity_ki;  ///< Q16 counts/tick -> Q31 duty per tick
  Gain velocity_ff;  ///< Q16 counts/tick -> Q31 duty
  Gain accel_ff;     ///< Q24 counts/tick² -> Q31 duty
  bool feed_forward = false;  ///< either feed-forward gain is nonzero (one test in the tick)
  std::int32_t integrator_limit_q31 = 0;
  std::int32_t effort_limit_q31 = 0;
  std::uint32_t effort_timeout_ticks = 0;
  std::int32_t velocity_command_limit_q16 = 0;  ///< clamp of the velocity loop's setpoint
  std::int32_t following_error_q16 = 0;
  std::int64_t quick_stop_decel_q32 = 0;  ///< counts/tick² (Q32.32), > 0
  std::int64_t ramp_accel_q32 = 0;        ///< velocity-mode acceleration, counts/tick²
  std::uint32_t stop_timeout_margin_ticks = 0;
  // Homing.
  HomingMethod homing_method = HomingMethod::none;
  std::int64_t homing_velocity_q32 = 0;  ///< signed, counts/tick
  std::int64_t homing_offset_counts = 0;
  std::int64_t homing_max_travel_counts = 0;
};

/// Derives the tick constants. servo_hz > 0; config validated beforehand (parameter table).
AxisTuning derive_tuning(const AxisConfig& config, double servo_hz);

}  // namespace vergence::fw
