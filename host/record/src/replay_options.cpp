// The window, the gate and the pace of a replay (replay_options.hpp).
#include "vergence/record/replay_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <utility>

namespace vergence::record {
namespace {

std::string seconds_text(double t_s) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", t_s);
  return s;
}

void check_time(const char* option, double t_s) {
  if (!std::isfinite(t_s) || t_s < 0.0)
    throw std::invalid_argument(std::string{option} + " " + seconds_text(t_s) +
                                ": expected seconds from the start of the recorded run (>= 0)");
}

bool before(const topics::Time& a, const topics::Time& b) {
  return a.sec != b.sec ? a.sec < b.sec : a.nanosec < b.nanosec;
}

}  // namespace

void check_window(const ReplayWindow& w, double end_s) {
  if (w.from_s) check_time("--from", *w.from_s);
  if (w.to_s) check_time("--to", *w.to_s);
  if (w.from_s && w.to_s && *w.from_s > *w.to_s)
    throw std::invalid_argument("--from " + seconds_text(*w.from_s) + " is after --to " +
                                seconds_text(*w.to_s) + ": the window would be empty");
  char end[32];
  std::snprintf(end, sizeof end, "%.1f", end_s);
  for (const auto& [option, t] : {std::pair{"--from", w.from_s}, std::pair{"--to", w.to_s}}) {
    if (t && *t > end_s)
      throw std::invalid_argument(std::string{option} + " " + seconds_text(*t) +
                                  " is after the recording's end (" + end +
                                  " s): give a time within it");
  }
}

namespace {

class SteadyPaceClock final : public PaceClock {
 public:
  std::chrono::steady_clock::time_point now() const override {
    return std::chrono::steady_clock::now();
  }
  void sleep_until(std::chrono::steady_clock::time_point t) override {
    std::this_thread::sleep_until(t);
  }
};

}  // namespace

PaceClock& steady_pace_clock() {
  static SteadyPaceClock clock;
  return clock;
}

Pacer::Pacer(double from_s, PaceClock& clock) : from_s_(from_s), clock_(clock) {}

void Pacer::at(double t_s) {
  if (t_s < from_s_) return;
  if (!anchor_t_s_) {
    anchor_t_s_ = t_s;
    anchor_wall_ = clock_.now();
    last_t_s_ = t_s;
    return;
  }
  if (t_s <= last_t_s_) return;
  last_t_s_ = t_s;
  const auto deadline =
      anchor_wall_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(t_s - *anchor_t_s_));
  if (clock_.now() < deadline) clock_.sleep_until(deadline);
}

FromTimeGate::FromTimeGate(std::shared_ptr<topics::Sink> inner, double from_s,
                           std::vector<std::string> always)
    : inner_(std::move(inner)),
      from_(topics::Time::from_seconds(from_s)),
      always_(std::move(always)) {
  if (!inner_) throw std::invalid_argument("FromTimeGate: no sink to gate");
}

void FromTimeGate::receive(const topics::Message& m) {
  if (before(m.stamp, from_) && std::find(always_.begin(), always_.end(), m.topic) == always_.end())
    return;
  inner_->receive(m);
}

}  // namespace vergence::record
