// Fixed-point odometry of the base at the servo rate: the bicycle model of the interfaces
// file (φ' = v·tan(s)/L, x' = v·sin φ, z' = v·cos φ, reference point the rear axle centre),
// integrated per tick with the midpoint heading.
//
// No drift from rounding: the position increments are the exact products of the integer wheel
// count delta and a Q1.31 sine/cosine, accumulated in int64 (Q31 wheel counts); the heading is
// a uint64 binary angle (2^64 = one turn) accumulated exactly from integer increments. What
// remains is not drift but scale: the sine/cosine (≤ 2e-9) and the 32-bit curvature constants
// (about 1e-9 relative, a wheelbase wrong by a nanometre). Bound, checked against a
// double-precision integration of the same counts over half an hour of driving
// (tests/firmware/core/odometry_test.cpp): heading ≤ 2e-9·(radians turned) + 1e-9 rad,
// position ≤ 2e-8·(distance travelled) + 1 µm.
//
// Range: |x|, |z| < 2^32 wheel counts (e.g. 33 km at 130 000 counts/m).
#pragma once

#include <cstdint>

#include "vergence/fw/axis_config.hpp"
#include "vergence/fw/fixed.hpp"

namespace vergence::fw {

struct OdometryConfig {
  double wheelbase_m = 0.5;       ///< L: rear (drive) axle to steered axle
  double wheel_radius_m = 0.1;    ///< drive wheel radius
  double max_steering_rad = 1.0;  ///< steering angles are clamped to ±this (≤ 60°)
};

/// Integrated pose in physical units.
struct OdometryPose {
  double x_m = 0.0;          ///< world x (to the left at the start)
  double z_m = 0.0;          ///< world z (forward at the start)
  double heading_rad = 0.0;  ///< φ in [-π, π), positive = turned left
  double distance_m = 0.0;   ///< signed path length (forward positive)
};

/// The raw integrator state (what telemetry increments are computed from).
struct OdometryState {
  std::int64_t x_q31 = 0;     ///< wheel counts · 2^31
  std::int64_t z_q31 = 0;     ///< wheel counts · 2^31
  std::uint64_t heading = 0;  ///< 2^64 = one turn
  std::int64_t wheel_counts = 0;
};

class Odometry {
 public:
  /// Main loop: scales from the configuration of the drive and steering axes.
  void configure(const OdometryConfig& config, const AxisConfig& drive, const AxisConfig& steering);
  void reset() { s_ = OdometryState{}; }

  /// One tick: drive wheel delta (counts, signed forward) and steering position (counts).
  VERGENCE_FW_HOT void step(std::int32_t drive_delta_counts, std::int64_t steering_counts) {
    if (steering_counts != last_steering_counts_) update_curvature(steering_counts);
    if (drive_delta_counts == 0) return;
    s_.wheel_counts += drive_delta_counts;
    // dφ = Δ·k, k in 2^-56 turn per count; shifted to the 2^64 scale.
    const std::int64_t dphi = (std::int64_t{drive_delta_counts} * curvature_) * 256;
    // dphi is a multiple of 256, so halving it by a shift is exact (no rounding towards zero
    // to mend, as dphi / 2 compiles to).
    const std::uint64_t mid = s_.heading + static_cast<std::uint64_t>(dphi >> 1);
    const auto mid_bam = static_cast<std::uint32_t>((mid + (1ull << 31)) >> 32);
    const SinCos sc = sin_cos_bam(mid_bam);
    s_.x_q31 += std::int64_t{drive_delta_counts} * sc.sin_q31;
    s_.z_q31 += std::int64_t{drive_delta_counts} * sc.cos_q31;
    s_.heading += static_cast<std::uint64_t>(dphi);
  }

  const OdometryState& state() const { return s_; }
  OdometryPose pose() const { return to_pose(s_); }
  OdometryPose to_pose(const OdometryState& s) const;
  double meters_per_count() const { return meters_per_count_; }
  /// Current curvature factor (for tests): 2^-56 turn per wheel count.
  std::int64_t curvature() const { return curvature_; }

 private:
  VERGENCE_FW_HOT void update_curvature(std::int64_t steering_counts) {
    last_steering_counts_ = steering_counts;
    // Steering angle as a binary angle, clamped to ±max.
    const std::int64_t bam = clamp_symmetric64(
        steering_to_bam_.apply_exact(saturate_i32(steering_counts)), max_steering_bam_);
    const SinCos sc = sin_cos_bam(static_cast<std::uint32_t>(bam));
    // tan s = sin s · (1/cos s), cos s ≥ 0.5 by the clamp.
    const std::uint32_t inv_cos_q30 = reciprocal_q30(static_cast<std::uint32_t>(sc.cos_q31));
    const std::int64_t tan_q30 = (std::int64_t{sc.sin_q31} * inv_cos_q30) >> 31;
    curvature_ = curvature_per_tan_.apply_exact(static_cast<std::int32_t>(tan_q30));
  }

  OdometryState s_{};
  double meters_per_count_ = 0.0;
  Gain steering_to_bam_{};  ///< steering counts -> 2^32-per-turn angle
  std::int64_t max_steering_bam_ = 0;
  Gain curvature_per_tan_{};  ///< tan(s) Q30 -> curvature, 2^-56 turn per count
  std::int64_t curvature_ = 0;
  std::int64_t last_steering_counts_ = 0;
};

}  // namespace vergence::fw
