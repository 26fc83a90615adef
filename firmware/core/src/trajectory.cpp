// Time-optimal acceleration-limited profiles, quantised to servo ticks. See trajectory.hpp.
#include "vergence/fw/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::fw {
namespace {

// Relative slack allowed when checking a quantised profile against its limits: the solve is
// exact in real arithmetic, this only absorbs double rounding.
constexpr double kLimitSlack = 1e-9;
// Guard against ceil() rounding a duration that is an integer up by one because of rounding.
constexpr double kTickEpsilon = 1e-9;

// Continuous solution in the frame of the motion direction s (±1): accelerate from u0 to vp
// (rate ±a), cruise at vp, decelerate from vp to 0. Times in ticks, velocities in u/tick.
struct ContinuousPhases {
  double s = 1.0;   // direction of the motion towards the target
  double u0 = 0.0;  // start velocity along s
  double vp = 0.0;  // cruise (peak) speed along s, >= 0
  double t1 = 0.0;  // ramp u0 -> vp
  double t2 = 0.0;  // cruise
  double t3 = 0.0;  // ramp vp -> 0
};

bool finite_positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

// Direction and the start velocity along it (Section "Profile shape" in trajectory.hpp):
// towards the target unless the axis cannot stop before it, in which case it goes past and
// comes back.
void choose_direction(double distance, double v0, double a, ContinuousPhases& ph) {
  const double stop_distance = v0 * std::fabs(v0) / (2.0 * a);
  const double beyond = distance - stop_distance;
  if (beyond > 0.0) {
    ph.s = 1.0;
  } else if (beyond < 0.0) {
    ph.s = -1.0;
  } else {
    ph.s = v0 >= 0.0 ? 1.0 : -1.0;
  }
  ph.u0 = ph.s * v0;
}

void fill_times(double ds, double a, ContinuousPhases& ph) {
  ph.t1 = std::fabs(ph.vp - ph.u0) / a;
  ph.t3 = ph.vp / a;
  const double d1 = 0.5 * (ph.u0 + ph.vp) * ph.t1;
  const double d3 = 0.5 * ph.vp * ph.t3;
  const double d2 = ds - d1 - d3;
  ph.t2 = ph.vp > 0.0 ? std::max(0.0, d2) / ph.vp : 0.0;
}

// Time-optimal continuous phases (tick units).
ContinuousPhases solve_optimal(double distance, double v0, double vmax, double a) {
  ContinuousPhases ph;
  choose_direction(distance, v0, a, ph);
  const double ds = ph.s * distance;
  // Peak speed without a cruise phase: (vp² - u0²)/2a + vp²/2a = ds.
  const double vp_triangle = std::sqrt(std::max(0.0, (2.0 * a * ds + ph.u0 * ph.u0) * 0.5));
  ph.vp = std::min(vp_triangle, vmax);
  fill_times(ds, a, ph);
  return ph;
}

// Continuous phases lasting exactly `duration` ticks (>= the optimum), slower cruise speed.
std::optional<ContinuousPhases> solve_fixed_duration(double distance, double v0, double vmax,
                                                     double a, double duration) {
  ContinuousPhases ph;
  choose_direction(distance, v0, a, ph);
  const double ds = ph.s * distance;
  const double u0 = ph.u0;
  // Branch vp >= u0: T = (vp - u0)/a + (ds + u0²/2a)/vp, a quadratic in vp.
  const double k = ds + u0 * u0 / (2.0 * a);
  const double b = u0 + a * duration;
  const double disc = b * b - 4.0 * a * k;
  double vp = -1.0;
  if (disc >= 0.0) {
    const double candidate = 0.5 * (b - std::sqrt(disc));
    if (candidate >= u0 || u0 <= 0.0) vp = candidate;
  }
  if (vp < 0.0 && u0 > 0.0) {
    // Branch vp < u0: T = u0/a + (ds - u0²/2a)/vp.
    const double denom = duration - u0 / a;
    const double num = ds - u0 * u0 / (2.0 * a);
    if (denom > 0.0 && num >= 0.0) vp = num / denom;
  }
  if (!(vp > 0.0) || vp > vmax * (1.0 + kLimitSlack)) return std::nullopt;
  ph.vp = std::min(vp, vmax);
  fill_times(ds, a, ph);
  return ph;
}

std::uint32_t ceil_ticks(double t) {
  const double c = std::ceil(t - kTickEpsilon);
  return c <= 0.0 ? 0u : static_cast<std::uint32_t>(c);
}

bool within(double value, double limit) {
  return std::fabs(value) <= limit * (1.0 + kLimitSlack);
}

// Solves the three-phase tick profile exactly for the integer phase lengths n1, n2, n3 (n1, n3
// >= 1): the displacement is linear in the cruise velocity vc,
//   D = (v0 + vc)/2·n1 + vc·n2 + vc/2·n3.
struct QuantisedPhases {
  double vc = 0.0, a1 = 0.0, a3 = 0.0;
};
QuantisedPhases solve_quantised(double distance, double v0, std::uint32_t n1, std::uint32_t n2,
                                std::uint32_t n3) {
  const double f1 = static_cast<double>(n1), f2 = static_cast<double>(n2),
               f3 = static_cast<double>(n3);
  QuantisedPhases q;
  q.vc = (distance - 0.5 * v0 * f1) / (0.5 * f1 + f2 + 0.5 * f3);
  q.a1 = (q.vc - v0) / f1;
  q.a3 = -q.vc / f3;
  return q;
}

void append_phase(TickProfile& p, std::uint32_t ticks, double acceleration) {
  if (ticks == 0) return;
  p.phases[p.phase_count++] = ProfilePhase{ticks, acceleration};
}

TickProfile empty_profile(double position, double v0, double target, double tick_hz) {
  TickProfile p;
  p.tick_hz = tick_hz;
  p.start_position = position;
  p.start_velocity = v0;
  p.target = target;
  return p;
}

// Quantises continuous phases, adjusting phase lengths until the exact solve meets the limits.
// fixed_total = 0: free duration (time-optimal); otherwise the total is held at fixed_total.
std::optional<TickProfile> quantise(double p0, double v0, double target, double vmax, double a,
                                    const ContinuousPhases& ph, std::uint32_t fixed_total,
                                    double tick_hz) {
  const double distance = target - p0;
  std::uint32_t n1 = std::max<std::uint32_t>(1u, ceil_ticks(ph.t1));
  std::uint32_t n3 = std::max<std::uint32_t>(1u, ceil_ticks(ph.t3));
  std::uint32_t n2 = ceil_ticks(ph.t2);
  if (fixed_total != 0) {
    if (n1 + n3 > fixed_total) return std::nullopt;
    n2 = fixed_total - n1 - n3;
  }
  for (int iteration = 0; iteration < 64; ++iteration) {
    const QuantisedPhases q = solve_quantised(distance, v0, n1, n2, n3);
    const bool v_ok = within(q.vc, vmax);
    const bool a1_ok = within(q.a1, a);
    const bool a3_ok = within(q.a3, a);
    if (v_ok && a1_ok && a3_ok) {
      TickProfile p = empty_profile(p0, v0, target, tick_hz);
      append_phase(p, n1, q.a1);
      append_phase(p, n2, 0.0);
      append_phase(p, n3, q.a3);
      return p;
    }
    if (fixed_total == 0) {
      if (!a1_ok) ++n1;
      if (!a3_ok) ++n3;
      if (!v_ok) ++n2;
    } else {
      if (n2 == 0 || !v_ok) return std::nullopt;
      if (!a1_ok) {
        ++n1;
      } else {
        ++n3;
      }
      --n2;
    }
  }
  return std::nullopt;
}

// Fallback that always meets the limits: decelerate to rest at (about) the maximum
// deceleration, then a rest-to-rest move to the target.
TickProfile plan_stop_then_move(double p0, double v0, double target, double vmax, double a,
                                double tick_hz) {
  TickProfile p = empty_profile(p0, v0, target, tick_hz);
  const std::uint32_t n_stop = std::max<std::uint32_t>(1u, ceil_ticks(std::fabs(v0) / a));
  const double a_stop = -v0 / static_cast<double>(n_stop);
  append_phase(p, n_stop, a_stop);
  const double p_stop = p0 + 0.5 * v0 * static_cast<double>(n_stop);
  const double distance = target - p_stop;
  if (distance == 0.0) return p;
  const ContinuousPhases ph = solve_optimal(distance, 0.0, vmax, a);
  const std::uint32_t n = std::max<std::uint32_t>(1u, ceil_ticks(ph.t1));
  const std::uint32_t n2 = ceil_ticks(ph.t2);
  const double vc = distance / static_cast<double>(n + n2);
  append_phase(p, n, vc / static_cast<double>(n));
  append_phase(p, n2, 0.0);
  append_phase(p, n, -vc / static_cast<double>(n));
  return p;
}

struct TickLimits {
  double vmax = 0.0;  // u/tick
  double a = 0.0;     // u/tick²
};

std::optional<PlanError> check_inputs(MotionState start, double target, MotionLimits limits,
                                      double tick_hz) {
  if (!finite_positive(tick_hz)) return PlanError::invalid_rate;
  if (!finite_positive(limits.max_velocity) || !finite_positive(limits.max_acceleration)) {
    return PlanError::invalid_limits;
  }
  if (!std::isfinite(start.position) || !std::isfinite(start.velocity) || !std::isfinite(target)) {
    return PlanError::invalid_state;
  }
  return std::nullopt;
}

TickLimits to_ticks(MotionLimits limits, double tick_hz) {
  return TickLimits{limits.max_velocity / tick_hz, limits.max_acceleration / (tick_hz * tick_hz)};
}

}  // namespace

const char* to_string(PlanError error) {
  switch (error) {
    case PlanError::invalid_limits:
      return "motion limits must be finite and > 0";
    case PlanError::invalid_state:
      return "start position, start velocity and target must be finite";
    case PlanError::invalid_rate:
      return "servo rate must be finite and > 0";
    case PlanError::too_long:
      return "move too long for the planner (more than 2^31 ticks)";
    case PlanError::size_mismatch:
      return "start, target and limit lists differ in length";
  }
  return "unknown plan error";
}

std::uint32_t TickProfile::total_ticks() const {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < phase_count; ++i)
    sum += phases[i].ticks;
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(sum, kMaxProfileTicks));
}

MotionState TickProfile::state_at_tick(std::uint32_t k) const {
  double p = start_position;
  double v = start_velocity;
  std::uint32_t remaining = k;
  for (std::size_t i = 0; i < phase_count; ++i) {
    const ProfilePhase& ph = phases[i];
    const std::uint32_t n = std::min(remaining, ph.ticks);
    const double dn = static_cast<double>(n);
    p += v * dn + 0.5 * ph.acceleration * dn * dn;
    v += ph.acceleration * dn;
    remaining -= n;
    if (remaining == 0) break;
  }
  if (k >= total_ticks()) return MotionState{target, 0.0};
  return MotionState{p, v};
}

MotionState TickProfile::state_at_s(double t_s) const {
  double t = t_s * tick_hz;  // ticks, fractional
  if (!(t > 0.0)) return MotionState{start_position, start_velocity * tick_hz};
  double p = start_position;
  double v = start_velocity;
  for (std::size_t i = 0; i < phase_count; ++i) {
    const ProfilePhase& ph = phases[i];
    const double dn = std::min(t, static_cast<double>(ph.ticks));
    p += v * dn + 0.5 * ph.acceleration * dn * dn;
    v += ph.acceleration * dn;
    t -= dn;
    if (t <= 0.0) return MotionState{p, v * tick_hz};
  }
  return MotionState{target, 0.0};
}

std::optional<double> time_optimal_duration_s(MotionState start, double target,
                                              MotionLimits limits) {
  if (check_inputs(start, target, limits, 1.0)) return std::nullopt;
  const ContinuousPhases ph = solve_optimal(target - start.position, start.velocity,
                                            limits.max_velocity, limits.max_acceleration);
  return ph.t1 + ph.t2 + ph.t3;
}

PlanResult<TickProfile> plan_move(MotionState start, double target, MotionLimits limits,
                                  double tick_hz) {
  PlanResult<TickProfile> result;
  if (const auto error = check_inputs(start, target, limits, tick_hz)) {
    result.error = *error;
    return result;
  }
  const TickLimits lim = to_ticks(limits, tick_hz);
  const double v0 = start.velocity / tick_hz;
  const double distance = target - start.position;
  if (distance == 0.0 && v0 == 0.0) {
    result.value = empty_profile(start.position, 0.0, target, tick_hz);
    return result;
  }
  const ContinuousPhases ph = solve_optimal(distance, v0, lim.vmax, lim.a);
  if (ph.t1 + ph.t2 + ph.t3 > 0.5 * static_cast<double>(kMaxProfileTicks)) {
    result.error = PlanError::too_long;
    return result;
  }
  auto quantised = quantise(start.position, v0, target, lim.vmax, lim.a, ph, 0, tick_hz);
  result.value = quantised
                     ? *quantised
                     : plan_stop_then_move(start.position, v0, target, lim.vmax, lim.a, tick_hz);
  return result;
}

std::optional<TickProfile> plan_move_in_ticks(MotionState start, double target, MotionLimits limits,
                                              double tick_hz, std::uint32_t ticks) {
  if (check_inputs(start, target, limits, tick_hz)) return std::nullopt;
  const TickLimits lim = to_ticks(limits, tick_hz);
  const double v0 = start.velocity / tick_hz;
  const double distance = target - start.position;
  if (distance == 0.0 && v0 == 0.0) {
    if (ticks != 0) return std::nullopt;
    return empty_profile(start.position, 0.0, target, tick_hz);
  }
  if (ticks == 0) return std::nullopt;
  const auto ph = solve_fixed_duration(distance, v0, lim.vmax, lim.a, static_cast<double>(ticks));
  if (!ph) return std::nullopt;
  return quantise(start.position, v0, target, lim.vmax, lim.a, *ph, ticks, tick_hz);
}

namespace {

// A profile of exactly `ticks` ticks for one axis, or empty. In order: the fixed-duration
// solve (a slower cruise); a brake-through profile (no cruise: brake more gently than the limit,
// through zero, and come back: what an axis braking onto its target at the full deceleration
// needs to take longer); brake to rest, then a rest-to-rest move (overshooting by one extra
// tick of braking when the stop lands exactly on the target). An axis already at rest on its
// target needs no motion: an empty profile, whatever `ticks`.
std::optional<TickProfile> plan_exact(const AxisMove& m, double tick_hz, std::uint32_t ticks) {
  if (m.start.velocity == 0.0 && m.target == m.start.position) {
    return empty_profile(m.start.position, 0.0, m.target, tick_hz);
  }
  if (auto p = plan_move_in_ticks(m.start, m.target, m.limits, tick_hz, ticks)) return p;
  if (m.start.velocity == 0.0 || ticks < 2) return std::nullopt;
  const TickLimits lim = to_ticks(m.limits, tick_hz);
  const double v0 = m.start.velocity / tick_hz;
  const double p0 = m.start.position;
  const double distance = m.target - p0;
  const double n = static_cast<double>(ticks);
  // Brake-through, phases (n1, 0, n3) with n1 + n3 = ticks: vc = c0 + c1·n3 (linear), and
  // |vc| <= a·n3 gives the shortest final ramp; two more lengths absorb rounding.
  const double c0 = (2.0 * distance - v0 * n) / n;
  const double c1 = v0 / n;
  if (std::fabs(c1) < lim.a) {
    const double lo = std::max({1.0, c0 / (lim.a - c1), -c0 / (lim.a + c1)});
    if (lo < n) {
      const std::uint32_t n3_lo = std::max<std::uint32_t>(1u, ceil_ticks(lo));
      for (std::uint32_t n3 = n3_lo; n3 < ticks && n3 < n3_lo + 3; ++n3) {
        const QuantisedPhases q = solve_quantised(distance, v0, ticks - n3, 0, n3);
        if (within(q.vc, lim.vmax) && within(q.a1, lim.a) && within(q.a3, lim.a)) {
          TickProfile p = empty_profile(p0, v0, m.target, tick_hz);
          append_phase(p, ticks - n3, q.a1);
          append_phase(p, n3, q.a3);
          return p;
        }
      }
    }
  }
  // Brake to rest (one phase), then rest to rest (at most three).
  const std::uint32_t n_stop = std::max<std::uint32_t>(1u, ceil_ticks(std::fabs(v0) / lim.a));
  for (std::uint32_t n_b = n_stop; n_b <= n_stop + 1 && n_b <= ticks; ++n_b) {
    const double p_b = p0 + 0.5 * v0 * static_cast<double>(n_b);
    TickProfile p = empty_profile(p0, v0, m.target, tick_hz);
    append_phase(p, n_b, -v0 / static_cast<double>(n_b));
    if (n_b == ticks) {
      if (p_b == m.target) return p;
      continue;
    }
    const auto rest =
        plan_move_in_ticks(MotionState{p_b, 0.0}, m.target, m.limits, tick_hz, ticks - n_b);
    if (!rest) continue;
    for (std::size_t i = 0; i < rest->phase_count; ++i)
      append_phase(p, rest->phases[i].ticks, rest->phases[i].acceleration);
    return p;
  }
  return std::nullopt;
}

// A duration from which plan_exact() always succeeds for this axis: the brake-then-move
// fallback is feasible for every duration at least this long (a rest-to-rest move can be
// stretched to any duration above its optimum).
std::uint32_t guaranteed_ticks(const AxisMove& m, double tick_hz) {
  const TickLimits lim = to_ticks(m.limits, tick_hz);
  const double v0 = m.start.velocity / tick_hz;
  std::uint32_t n_b = 0;
  double p_b = m.start.position;
  if (v0 != 0.0) {
    n_b = std::max<std::uint32_t>(1u, ceil_ticks(std::fabs(v0) / lim.a));
    p_b = m.start.position + 0.5 * v0 * static_cast<double>(n_b);
    if (p_b == m.target) {
      ++n_b;  // the overshooting variant: the stop alone fits one duration only
      p_b = m.start.position + 0.5 * v0 * static_cast<double>(n_b);
    }
  }
  const auto rest = plan_move(MotionState{p_b, 0.0}, m.target, m.limits, tick_hz);
  const std::uint64_t g = std::uint64_t{n_b} + (rest.ok() ? rest.value->total_ticks() : 0u);
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(g, kMaxProfileTicks));
}

// Durations tried one by one above the slowest axis' optimum before jumping to the duration
// that is guaranteed to work, and after it.
constexpr std::uint32_t kLinearProbes = 8;

// The synchronised plan shared by plan_synchronized() and saccade_duration_s(), so that the
// two agree tick for tick. move_at(i) gives axis i; out (empty: not wanted) gets the profiles.
// Bounded: at most count time-optimal plans, 2·kLinearProbes + 1 probes of count fixed-duration
// plans, and count guaranteed-duration plans. No allocation.
template <typename MoveAt>
PlanResult<SyncPlanInfo> synchronize(std::size_t count, MoveAt&& move_at, double tick_hz,
                                     std::span<TickProfile> out) {
  PlanResult<SyncPlanInfo> result;
  if (!finite_positive(tick_hz)) {
    result.error = PlanError::invalid_rate;
    return result;
  }
  TickProfile scratch;
  auto slot = [&](std::size_t i) -> TickProfile& { return out.empty() ? scratch : out[i]; };
  std::uint32_t t_min = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const AxisMove m = move_at(i);
    auto optimal = plan_move(m.start, m.target, m.limits, tick_hz);
    if (!optimal.ok()) {
      result.error = optimal.error;
      return result;
    }
    t_min = std::max(t_min, optimal.value->total_ticks());
  }
  // Plans every axis to last `ticks`; returns count on success, else the first axis that
  // cannot (tried first next time, so that a failing probe costs one plan).
  std::size_t hard = 0;
  auto probe = [&](std::uint32_t ticks) {
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = (hard + k) % count;
      auto p = plan_exact(move_at(i), tick_hz, ticks);
      if (!p) {
        hard = i;
        return false;
      }
      slot(i) = *p;
    }
    return true;
  };
  auto fits = [&](std::uint32_t ticks) {
    return ticks <= kMaxProfileTicks - kLinearProbes && probe(ticks);
  };
  std::uint32_t total = t_min;
  bool found = false;
  for (std::uint32_t k = 0; k < kLinearProbes && !found; ++k) {
    found = fits(t_min + k);
    if (found) total = t_min + k;
  }
  if (!found) {
    std::uint32_t guaranteed = t_min + kLinearProbes;
    for (std::size_t i = 0; i < count; ++i)
      guaranteed = std::max(guaranteed, guaranteed_ticks(move_at(i), tick_hz));
    for (std::uint32_t k = 0; k <= kLinearProbes && !found; ++k) {
      found = fits(guaranteed + k);
      if (found) total = guaranteed + k;
    }
  }
  SyncPlanInfo info;
  if (found) {
    info.total_ticks = total;
    info.synchronized_mask = count >= 32 ? 0xffffffffu : (1u << count) - 1u;
  } else {
    // Not expected (the brake-then-move fallback covers every duration from `guaranteed`):
    // each axis that cannot meet the slowest optimum moves time-optimally, arrives early and
    // holds, with its bit clear.
    info.total_ticks = t_min;
    for (std::size_t i = 0; i < count; ++i) {
      if (auto p = plan_exact(move_at(i), tick_hz, t_min)) {
        slot(i) = *p;
        if (i < 32) info.synchronized_mask |= 1u << i;
      } else {
        const AxisMove m = move_at(i);
        slot(i) = *plan_move(m.start, m.target, m.limits, tick_hz).value;
      }
    }
  }
  result.value = info;
  return result;
}

}  // namespace

PlanResult<SyncPlanInfo> plan_synchronized(std::span<const AxisMove> moves, double tick_hz,
                                           std::span<TickProfile> out) {
  if (out.size() != moves.size() || moves.size() > 32) {
    PlanResult<SyncPlanInfo> result;
    result.error = PlanError::size_mismatch;
    return result;
  }
  return synchronize(
      moves.size(), [&](std::size_t i) -> const AxisMove& { return moves[i]; }, tick_hz, out);
}

namespace {
PlanResult<double> to_seconds(const PlanResult<SyncPlanInfo>& sync, double tick_hz) {
  PlanResult<double> result;
  result.error = sync.error;
  if (sync.ok()) result.value = static_cast<double>(sync.value->total_ticks) / tick_hz;
  return result;
}
}  // namespace

PlanResult<double> saccade_duration_s(std::span<const AxisMove> moves, double tick_hz) {
  return to_seconds(
      synchronize(moves.size(), [&](std::size_t i) -> const AxisMove& { return moves[i]; }, tick_hz,
                  {}),
      tick_hz);
}

PlanResult<double> saccade_duration_s(std::span<const double> start, std::span<const double> target,
                                      std::span<const MotionLimits> limits, double tick_hz) {
  if (start.size() != target.size() || start.size() != limits.size()) {
    PlanResult<double> result;
    result.error = PlanError::size_mismatch;
    return result;
  }
  const auto move_at = [&](std::size_t i) {
    return AxisMove{MotionState{start[i], 0.0}, target[i], limits[i]};
  };
  return to_seconds(synchronize(start.size(), move_at, tick_hz, {}), tick_hz);
}

}  // namespace vergence::fw
