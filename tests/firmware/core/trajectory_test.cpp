// Planner tests: limits, exact arrival, durations against the continuous optimum and the pure
// duration function, synchronised arrival, replanning from a moving state.
#include "vergence/fw/trajectory.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <span>

namespace vergence::fw {
namespace {

constexpr double kHz = 10000.0;

// Checks a profile tick by tick: acceleration within the limit in every phase, velocity within
// max(limit, |start velocity|) at every tick, and rest exactly at the target at the end.
void expect_within_limits(const TickProfile& p, MotionLimits limits) {
  const double a_tick = limits.max_acceleration / (kHz * kHz);
  const double v_tick = limits.max_velocity / kHz;
  const double v_bound = std::max(v_tick, std::fabs(p.start_velocity)) * (1.0 + 1e-9);
  double v = p.start_velocity;
  double pos = p.start_position;
  for (std::size_t i = 0; i < p.phase_count; ++i) {
    EXPECT_LE(std::fabs(p.phases[i].acceleration), a_tick * (1.0 + 1e-9)) << "phase " << i;
    // Velocity is linear within a phase, so its extremes are at the phase ends.
    const double n = static_cast<double>(p.phases[i].ticks);
    pos += v * n + 0.5 * p.phases[i].acceleration * n * n;
    v += p.phases[i].acceleration * n;
    EXPECT_LE(std::fabs(v), v_bound) << "end of phase " << i;
  }
  const double scale = std::max(1.0, std::fabs(p.target));
  EXPECT_NEAR(pos, p.target, 1e-9 * scale);
  EXPECT_NEAR(v, 0.0, 1e-12 * scale);
}

TEST(Trajectory, RestToRestMeetsLimitsAndOptimum) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), vmax(0.5, 20.0), amax(1.0, 2000.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const MotionLimits lim{vmax(rng), amax(rng)};
    const MotionState start{pos(rng), 0.0};
    const double target = pos(rng);
    const auto plan = plan_move(start, target, lim, kHz);
    ASSERT_TRUE(plan.ok());
    expect_within_limits(*plan.value, lim);
    const double optimum = *time_optimal_duration_s(start, target, lim);
    EXPECT_GE(plan.value->duration_s(), optimum - 1e-9);
    EXPECT_LE(plan.value->duration_s(), optimum + 3.0 / kHz + 1e-9);
  }
}

TEST(Trajectory, FromMovingStateMeetsLimits) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), unit(-1.0, 1.0), amax(1.0, 2000.0);
  int near_optimal = 0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    const MotionLimits lim{5.0, amax(rng)};
    const MotionState start{pos(rng), 5.0 * unit(rng)};
    const double target = pos(rng);
    const auto plan = plan_move(start, target, lim, kHz);
    ASSERT_TRUE(plan.ok());
    expect_within_limits(*plan.value, lim);
    const double optimum = *time_optimal_duration_s(start, target, lim);
    EXPECT_GE(plan.value->duration_s(), optimum - 1e-9);
    if (plan.value->duration_s() <= optimum + 3.0 / kHz + 1e-9) ++near_optimal;
  }
  // The stop-then-move fallback is allowed to lose time, but only rarely.
  EXPECT_GE(near_optimal, trials * 95 / 100);
}

TEST(Trajectory, ContinuousOptimumClosedForms) {
  // Triangular: D = 1, a = 4 -> t = 2·sqrt(D/a) = 1 s.
  EXPECT_NEAR(*time_optimal_duration_s({0.0, 0.0}, 1.0, {100.0, 4.0}), 1.0, 1e-12);
  // Trapezoidal: D = 10, v = 2, a = 4 -> t = D/v + v/a = 5.5 s.
  EXPECT_NEAR(*time_optimal_duration_s({0.0, 0.0}, 10.0, {2.0, 4.0}), 5.5, 1e-12);
  // Moving away at 2 with a = 4: stop (0.5 s, 0.5 back), then 1.5 triangular -> 2·sqrt(1.5/4).
  EXPECT_NEAR(*time_optimal_duration_s({0.0, -2.0}, 1.0, {100.0, 4.0}),
              0.5 + 2.0 * std::sqrt(1.5 / 4.0), 1e-12);
}

TEST(Trajectory, ZeroMoveIsEmpty) {
  const auto plan = plan_move({1.0, 0.0}, 1.0, {1.0, 1.0}, kHz);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan.value->total_ticks(), 0u);
  EXPECT_EQ(plan.value->state_at_tick(5).position, 1.0);
}

TEST(Trajectory, RefusesBadInput) {
  EXPECT_EQ(plan_move({0.0, 0.0}, 1.0, {0.0, 1.0}, kHz).error, PlanError::invalid_limits);
  EXPECT_EQ(plan_move({0.0, 0.0}, 1.0, {1.0, -1.0}, kHz).error, PlanError::invalid_limits);
  EXPECT_EQ(plan_move({0.0, std::numeric_limits<double>::quiet_NaN()}, 1.0, {1.0, 1.0}, kHz).error,
            PlanError::invalid_state);
  EXPECT_EQ(plan_move({0.0, 0.0}, std::numeric_limits<double>::infinity(), {1.0, 1.0}, kHz).error,
            PlanError::invalid_state);
  EXPECT_EQ(plan_move({0.0, 0.0}, 1.0, {1.0, 1.0}, 0.0).error, PlanError::invalid_rate);
  EXPECT_EQ(plan_move({0.0, 0.0}, 1e30, {1e-30, 1.0}, kHz).error, PlanError::too_long);
  const std::array<double, 2> two{0.0, 0.0};
  const std::array<double, 1> one{0.0};
  const std::array<MotionLimits, 2> lim{};
  EXPECT_EQ(saccade_duration_s(two, one, lim).error, PlanError::size_mismatch);
  EXPECT_STREQ(to_string(PlanError::invalid_limits), "motion limits must be finite and > 0");
}

TEST(Trajectory, SynchronisedSaccadeArrivesTogether) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), vmax(1.0, 10.0), amax(10.0, 500.0);
  for (int trial = 0; trial < 300; ++trial) {
    std::array<AxisMove, 4> moves{};
    for (auto& m : moves)
      m = AxisMove{{pos(rng), 0.0}, pos(rng), {vmax(rng), amax(rng)}};
    std::array<TickProfile, 4> out{};
    const auto info = plan_synchronized(moves, kHz, out);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info.value->synchronized_mask, 0xfu);
    for (std::size_t i = 0; i < moves.size(); ++i) {
      EXPECT_EQ(out[i].total_ticks(), info.value->total_ticks) << "axis " << i;
      expect_within_limits(out[i], moves[i].limits);
    }
    const auto duration = saccade_duration_s(moves, kHz);
    ASSERT_TRUE(duration.ok());
    EXPECT_DOUBLE_EQ(*duration.value, static_cast<double>(info.value->total_ticks) / kHz);
  }
}

// An axis braking onto its target at exactly the full deceleration (the stop distance equals
// the distance to go): the only time-optimal way is to keep braking, so taking longer needs a
// gentler brake through zero and a short return. Dyadic numbers keep the stop distance exact
// in double (v0 = k·2^-16 u/tick, a = 2^-e u/tick²).
AxisMove exact_brake_axis(int k, int e, double start = 0.0) {
  const double v0_tick = k * std::ldexp(1.0, -16);
  const double a_tick = std::ldexp(1.0, -e);
  const double stop = v0_tick * v0_tick / (2.0 * a_tick);
  return AxisMove{{start, v0_tick * kHz}, start + stop, {2.0 * v0_tick * kHz, a_tick * kHz * kHz}};
}

// All axes of a synchronised plan: the same duration (an axis at rest on its target excepted,
// its profile is empty), within the limits, starting exactly from the given state (position,
// velocity) and changing the velocity by at most one tick of acceleration in the first tick.
void expect_synchronised(std::span<const AxisMove> moves, std::span<const TickProfile> out,
                         const SyncPlanInfo& info) {
  ASSERT_EQ(moves.size(), out.size());
  EXPECT_EQ(info.synchronized_mask, (1u << moves.size()) - 1u);
  std::uint32_t slowest_optimum = 0;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const AxisMove& m = moves[i];
    const auto optimal = plan_move(m.start, m.target, m.limits, kHz);
    ASSERT_TRUE(optimal.ok());
    slowest_optimum = std::max(slowest_optimum, optimal.value->total_ticks());
    const bool null_move = m.start.velocity == 0.0 && m.target == m.start.position;
    if (!null_move) {
      EXPECT_EQ(out[i].total_ticks(), info.total_ticks) << "axis " << i;
    }
    expect_within_limits(out[i], m.limits);
    const MotionState s0 = out[i].state_at_tick(0);
    if (!null_move) {
      EXPECT_EQ(s0.position, m.start.position) << "axis " << i;
      EXPECT_NEAR(s0.velocity * kHz, m.start.velocity, 1e-12 * std::fabs(m.start.velocity));
      const MotionState s1 = out[i].state_at_tick(1);
      EXPECT_LE(std::fabs(s1.velocity - s0.velocity),
                m.limits.max_acceleration / (kHz * kHz) * (1.0 + 1e-9))
          << "axis " << i;
    }
  }
  EXPECT_GE(info.total_ticks, slowest_optimum);
  const auto duration = saccade_duration_s(moves, kHz);
  ASSERT_TRUE(duration.ok());
  EXPECT_EQ(*duration.value, static_cast<double>(info.total_ticks) / kHz);
}

TEST(Trajectory, SynchronisedSaccadeStretchesAnAxisBrakingOntoItsTarget) {
  // Axis 0 is 1024 ticks from stopping exactly on its target; axis 1 needs about 2000 ticks.
  const std::array<AxisMove, 2> moves{exact_brake_axis(64, 20),
                                      AxisMove{{0.0, 0.0}, 1.0, {10.0, 100.0}}};
  std::array<TickProfile, 2> out{};
  const auto info = plan_synchronized(moves, kHz, out);
  ASSERT_TRUE(info.ok());
  EXPECT_GT(info.value->total_ticks, 1100u);
  expect_synchronised(moves, out, *info.value);
  // The profile goes past the target (gently braking through zero) and comes back.
  double furthest = 0.0;
  for (std::uint32_t k = 0; k <= out[0].total_ticks(); ++k)
    furthest = std::max(furthest, out[0].state_at_tick(k).position);
  EXPECT_GT(furthest, moves[0].target);
}

TEST(Trajectory, SynchronisedSaccadeFromMovingStartsArrivesTogether) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), unit(-1.0, 1.0), vmax(1.0, 10.0),
      amax(10.0, 500.0);
  std::uniform_int_distribution<int> brake_k(1, 1000), brake_e(16, 22), pick(0, 5);
  std::uint32_t beyond_optimum = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::array<AxisMove, 4> moves{};
    for (auto& m : moves) {
      const int kind = pick(rng);
      if (kind == 0) {
        m = exact_brake_axis(brake_k(rng), brake_e(rng), pos(rng));
      } else {
        const MotionLimits lim{vmax(rng), amax(rng)};
        const double v0 = kind == 1 ? lim.max_velocity * (unit(rng) < 0.0 ? -1.0 : 1.0)
                                    : lim.max_velocity * unit(rng);
        m = AxisMove{{pos(rng), v0}, pos(rng), lim};
      }
    }
    std::array<TickProfile, 4> out{};
    const auto info = plan_synchronized(moves, kHz, out);
    ASSERT_TRUE(info.ok());
    expect_synchronised(moves, out, *info.value);
    std::uint32_t slowest = 0;
    for (const AxisMove& m : moves)
      slowest = std::max(slowest, plan_move(m.start, m.target, m.limits, kHz).value->total_ticks());
    beyond_optimum = std::max(beyond_optimum, info.value->total_ticks - slowest);
  }
  // Every axis could meet the slowest axis' optimum: no longer duration was needed.
  EXPECT_EQ(beyond_optimum, 0u);
}

TEST(Trajectory, ReplannedSynchronisedSaccadeIsContinuous) {
  // A synchronised saccade from rest, replanned at several ticks to new targets (and to the same
  // ones) from the reference state: every replan arrives together, no velocity jump.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), frac(0.0, 1.0), vmax(1.0, 10.0),
      amax(10.0, 500.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<AxisMove, 4> moves{};
    for (auto& m : moves)
      m = AxisMove{{pos(rng), 0.0}, pos(rng), {vmax(rng), amax(rng)}};
    std::array<TickProfile, 4> first{};
    const auto info = plan_synchronized(moves, kHz, first);
    ASSERT_TRUE(info.ok());
    const auto k = static_cast<std::uint32_t>(frac(rng) * info.value->total_ticks);
    std::array<AxisMove, 4> again = moves;
    for (std::size_t i = 0; i < again.size(); ++i) {
      const MotionState s = first[i].state_at_tick(k);
      again[i].start = {s.position, s.velocity * kHz};
      if (trial % 2 == 1) again[i].target = pos(rng);
    }
    std::array<TickProfile, 4> second{};
    const auto replanned = plan_synchronized(again, kHz, second);
    ASSERT_TRUE(replanned.ok());
    expect_synchronised(again, second, *replanned.value);
  }
}

TEST(Trajectory, SynchronisedSaccadeWithAnAxisAlreadyThere) {
  const std::array<AxisMove, 2> moves{AxisMove{{0.3, 0.0}, 0.3, {1.0, 10.0}},
                                      AxisMove{{0.0, 0.0}, 0.5, {1.0, 10.0}}};
  std::array<TickProfile, 2> out{};
  const auto info = plan_synchronized(moves, kHz, out);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(out[0].total_ticks(), 0u);  // nothing to do: holds
  expect_synchronised(moves, out, *info.value);
}

TEST(Trajectory, SaccadeDurationFromRestMatchesPlanner) {
  const std::array<double, 4> start{0.0, 0.1, 0.05, 0.05};
  const std::array<double, 4> target{0.5, -0.2, 0.1, 0.12};
  const std::array<MotionLimits, 4> limits{
      {{8.0, 100.0}, {6.0, 80.0}, {10.0, 200.0}, {10.0, 200.0}}};
  const auto d = saccade_duration_s(start, target, limits);
  ASSERT_TRUE(d.ok());
  double slowest = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    slowest = std::max(slowest, *time_optimal_duration_s({start[i], 0.0}, target[i], limits[i]));
  }
  EXPECT_GE(*d.value, slowest - 1e-12);
  EXPECT_LE(*d.value, slowest + 3.0 / kHz);
}

TEST(Trajectory, ReplanMidMoveKeepsPositionAndVelocity) {
  const MotionLimits lim{4.0, 40.0};
  const auto first = plan_move({0.0, 0.0}, 1.0, lim, kHz);
  ASSERT_TRUE(first.ok());
  for (std::uint32_t k : {100u, 1000u, 2500u, 3000u}) {
    const MotionState now = first.value->state_at_tick(k);
    // New targets behind, ahead and far ahead, from the moving state (velocity in u/s).
    for (double target : {-0.5, 0.3, 2.0}) {
      const auto second = plan_move({now.position, now.velocity * kHz}, target, lim, kHz);
      ASSERT_TRUE(second.ok());
      const MotionState s0 = second.value->state_at_tick(0);
      EXPECT_DOUBLE_EQ(s0.position, now.position);
      EXPECT_NEAR(s0.velocity, now.velocity, 1e-15);
      // One tick later the velocity has changed by at most one tick of acceleration.
      const MotionState s1 = second.value->state_at_tick(1);
      EXPECT_LE(std::fabs(s1.velocity - now.velocity), lim.max_acceleration / (kHz * kHz) * 1.001);
      expect_within_limits(*second.value, lim);
    }
  }
}

TEST(Trajectory, StateAtSecondsInterpolates) {
  const auto plan = plan_move({0.0, 0.0}, 1.0, {100.0, 4.0}, kHz);
  ASSERT_TRUE(plan.ok());
  const double t = plan.value->duration_s();
  EXPECT_NEAR(plan.value->state_at_s(0.5 * t).position, 0.5, 1e-6);
  EXPECT_NEAR(plan.value->state_at_s(0.5 * t).velocity, 2.0, 1e-3);
  EXPECT_EQ(plan.value->state_at_s(t + 1.0).position, 1.0);
}

}  // namespace
}  // namespace vergence::fw
