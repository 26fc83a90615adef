#include "vergence/link/clock_sync.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::link {

void ClockSync::add(std::uint64_t t0, std::uint64_t t1, std::uint64_t t2, std::uint64_t t3) {
  const double h0 = static_cast<double>(t0);
  const double n1 = static_cast<double>(t1);
  const double n2 = static_cast<double>(t2);
  const double h3 = static_cast<double>(t3);
  const double offset = ((n1 - h0) + (n2 - h3)) / 2.0;
  const double delay = std::max(0.0, (h3 - h0) - (n2 - n1));
  last_delay_us_ = delay;
  samples_.push_back({(h0 + h3) / 2.0, offset, delay});
  while (samples_.size() > options_.window)
    samples_.pop_front();
  fitted_ = false;
}

void ClockSync::fit() const {
  if (fitted_) return;
  fitted_ = true;
  double min_delay = samples_.front().delay_us;
  for (const auto& s : samples_)
    min_delay = std::min(min_delay, s.delay_us);
  ref_us_ = samples_.back().host_us;
  // Least squares offset = intercept + slope * (host - ref) over the low-delay samples.
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& s : samples_) {
    if (s.delay_us > min_delay + options_.delay_tolerance_us) continue;
    const double x = s.host_us - ref_us_;
    n += 1;
    sx += x;
    sy += s.offset_us;
    sxx += x * x;
    sxy += x * s.offset_us;
  }
  const double denominator = n * sxx - sx * sx;
  // Two samples close in time say nothing reliable about drift: require a spread of 1 ms.
  if (n >= 2 && denominator > n * n * 1e6) {
    slope_ = (n * sxy - sx * sy) / denominator;
    intercept_ = (sy - slope_ * sx) / n;
  } else {
    slope_ = 0;
    intercept_ = sy / n;
  }
}

double ClockSync::offset_us(double host_us) const {
  if (samples_.empty()) return 0;
  fit();
  return intercept_ + slope_ * (host_us - ref_us_);
}

double ClockSync::drift_ppm() const {
  if (samples_.empty()) return 0;
  fit();
  return slope_ * 1e6;
}

double ClockSync::host_from_node_us(double node_us) const {
  if (samples_.empty()) return node_us;
  fit();
  // node = host + intercept + slope (host - ref)  =>  host = (node - intercept + slope ref) / (1 +
  // slope)
  return (node_us - intercept_ + slope_ * ref_us_) / (1.0 + slope_);
}

std::uint64_t ClockSync::unwrap_node_us(std::uint32_t stamp, double host_now_us) const {
  const double node_now = node_from_host_us(host_now_us);
  const auto now = static_cast<std::int64_t>(std::max(0.0, node_now));
  constexpr std::int64_t kPeriod = std::int64_t{1} << 32;
  const std::int64_t base = now - (now % kPeriod);
  std::int64_t best = base + stamp;
  for (const std::int64_t candidate : {best - kPeriod, best + kPeriod}) {
    if (candidate >= 0 && std::llabs(candidate - now) < std::llabs(best - now)) best = candidate;
  }
  return static_cast<std::uint64_t>(best);
}

std::uint32_t SequenceTracker::observe(std::uint16_t seq) {
  ++received_;
  if (!started_) {
    started_ = true;
    expected_ = static_cast<std::uint16_t>(seq + 1U);
    return 0;
  }
  const auto ahead = static_cast<std::uint16_t>(seq - expected_);
  if (ahead >= 0x8000U) {  // behind what we expect: a duplicate or a late arrival
    ++stale_;
    return 0;
  }
  expected_ = static_cast<std::uint16_t>(seq + 1U);
  if (ahead == 0) return 0;
  ++gaps_;
  lost_ += ahead;
  return ahead;
}

}  // namespace vergence::link
