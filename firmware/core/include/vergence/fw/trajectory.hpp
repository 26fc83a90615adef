// Time-optimal acceleration-limited point-to-point profiles, multi-axis synchronised saccades
// and the saccade-duration function the host uses to predict saccade costs.
//
// The planner is unit-agnostic: positions in any unit u (radians on the host, encoder counts in
// the firmware), velocities in u/s, accelerations in u/s². It runs in the main loop (or on the
// host) in double precision. Its output is quantised to whole servo ticks, so the duration the
// host predicts is exactly the number of ticks the firmware will run, and the servo tick can
// replay the profile by exact fixed-point recurrences (TrajectoryRunner in
// trajectory_runner.hpp) with no per-tick division or square root.
//
// Profile shape (up to four phases of constant acceleration):
//   [optional stop]  accelerate/decelerate from v0 to the cruise velocity vc,
//   cruise at vc,    decelerate from vc to rest at the target.
// Every profile starts from an arbitrary (position, velocity) and ends at rest on the target,
// so replanning mid-move from the current reference state never makes the velocity jump.
//
// Guarantees (tested in tests/firmware/core/trajectory_test.cpp):
//   * |velocity| ≤ max_velocity and |acceleration| ≤ max_acceleration at every tick (to 1e-9
//     relative), except that a start velocity above the limit is brought down at the limit
//     deceleration;
//   * the profile ends exactly at the target at rest;
//   * the quantised duration exceeds the continuous time optimum by at most 3 ticks for moves
//     that do not need the stop fallback.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace vergence::fw {

/// Default servo rate (Hz); the controller's rate is a parameter.
inline constexpr double kDefaultServoRateHz = 10000.0;

/// Kinematic limits of one axis. Both must be finite and > 0.
struct MotionLimits {
  double max_velocity = 0.0;      ///< u/s
  double max_acceleration = 0.0;  ///< u/s² (also the deceleration)
};

/// Position and velocity of one axis.
struct MotionState {
  double position = 0.0;  ///< u
  double velocity = 0.0;  ///< u/s (u/tick inside TickProfile)
};

/// One phase of constant acceleration lasting a whole number of ticks.
struct ProfilePhase {
  std::uint32_t ticks = 0;
  double acceleration = 0.0;  ///< u/tick²
};

/// A planned move of one axis, in tick units: time in ticks, velocity in u/tick, acceleration
/// in u/tick². Converting to seconds uses tick_hz.
struct TickProfile {
  static constexpr std::size_t kMaxPhases = 4;

  double tick_hz = kDefaultServoRateHz;
  double start_position = 0.0;  ///< u
  double start_velocity = 0.0;  ///< u/tick
  double target = 0.0;          ///< u, where the profile ends at rest
  std::array<ProfilePhase, kMaxPhases> phases{};
  std::size_t phase_count = 0;

  std::uint32_t total_ticks() const;
  double duration_s() const { return static_cast<double>(total_ticks()) / tick_hz; }
  /// State k ticks after the start (velocity in u/tick); clamps to the end state past the end.
  MotionState state_at_tick(std::uint32_t k) const;
  /// State t seconds after the start, in u and u/s (piecewise-quadratic interpolation).
  MotionState state_at_s(double t_s) const;
};

/// Why a plan was refused.
enum class PlanError : std::uint8_t {
  invalid_limits,  ///< a limit is not finite or not > 0
  invalid_state,   ///< start position, velocity or target not finite
  invalid_rate,    ///< tick rate not finite or not > 0
  too_long,        ///< the move would last more than kMaxProfileTicks
  size_mismatch,   ///< multi-axis spans of different lengths
};
const char* to_string(PlanError error);

/// Longest profile the planner produces (about 2 days at 10 kHz; bounds the arithmetic).
inline constexpr std::uint32_t kMaxProfileTicks = 0x7fffffffu;

template <typename T>
struct PlanResult {
  std::optional<T> value;
  PlanError error = PlanError::invalid_state;
  bool ok() const { return value.has_value(); }
};

/// Continuous-time optimum (no tick quantisation): the least time in which an axis at `start`
/// (u, u/s) can come to rest at `target` within `limits`. The reference the quantised planner is
/// tested against.
std::optional<double> time_optimal_duration_s(MotionState start, double target,
                                              MotionLimits limits);

/// The time-optimal tick-quantised profile from `start` (u, u/s) to rest at `target`.
PlanResult<TickProfile> plan_move(MotionState start, double target, MotionLimits limits,
                                  double tick_hz = kDefaultServoRateHz);

/// A profile from `start` to rest at `target` lasting exactly `ticks` ticks, within `limits`.
/// Empty when that is not possible (ticks shorter than the optimum, or a start velocity that
/// forces an earlier arrival).
std::optional<TickProfile> plan_move_in_ticks(MotionState start, double target, MotionLimits limits,
                                              double tick_hz, std::uint32_t ticks);

/// One axis of a multi-axis move.
struct AxisMove {
  MotionState start;  ///< u, u/s
  double target = 0.0;
  MotionLimits limits;
};

/// Result of a synchronised plan.
struct SyncPlanInfo {
  /// The common duration, in ticks: the shortest, from the slowest axis' time-optimal one up,
  /// that every axis can meet exactly (in practice always the slowest axis' optimum).
  std::uint32_t total_ticks = 0;
  /// Bit i set when axis i arrives exactly at total_ticks (an axis already at rest on its
  /// target has an empty profile and counts as arrived). Every bit is set unless the search
  /// failed, which the brake-then-move fallback rules out; a clear bit would mean that axis
  /// moves time-optimally, arrives earlier and holds.
  std::uint32_t synchronized_mask = 0;
};

/// Plans every axis so that all arrive together on the same tick, from any start state
/// (replanning mid-move). Each axis is planned to the common duration by, in order: a slower
/// cruise; a brake-through profile (brake more gently than the limit, go past the target and
/// come back: an axis braking onto its target at full deceleration cannot take longer
/// otherwise); brake to rest, then a rest-to-rest move. The common duration is searched from the
/// slowest axis' optimum up (8 durations, then from one every axis is guaranteed to meet, 9
/// more). Bounded, no allocation; the overshoot of the brake-through and brake-then-move
/// profiles is not checked against soft limits (the planner does not know them).
/// `out` must have the size of `moves` (at most 32).
PlanResult<SyncPlanInfo> plan_synchronized(std::span<const AxisMove> moves, double tick_hz,
                                           std::span<TickProfile> out);

/// The duration in seconds of a synchronised saccade: what plan_synchronized() will take,
/// tick for tick. Pure; the host's active-vision selection calls it to weigh saccade costs.
PlanResult<double> saccade_duration_s(std::span<const AxisMove> moves,
                                      double tick_hz = kDefaultServoRateHz);

/// Same, for a saccade from rest: start and target positions (e.g. radians) and limits per axis.
PlanResult<double> saccade_duration_s(std::span<const double> start, std::span<const double> target,
                                      std::span<const MotionLimits> limits,
                                      double tick_hz = kDefaultServoRateHz);

}  // namespace vergence::fw
