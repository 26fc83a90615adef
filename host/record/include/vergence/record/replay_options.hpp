// What every kind of replay takes from its command line besides the pipeline's own options
// (docs/recording.md, "Replay"): the window of the recording it replays (--from, --to), the
// sinks that only see that window, and its pace (--realtime). The vision robot's replay
// (`vergence replay`) uses them; a replay of another kind of recording uses the same.
//
// A replay of active vision cannot start fresh at --from: what the head looked at depends on
// what it decided before. So --from is a seek: the replay runs from the start, as fast as it
// can, and only from --from on do the sinks see its messages and does --realtime pace it.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/topics/bus.hpp"

namespace vergence::record {

// Seconds of the recording's own time base (the run's: from the start of the run).
struct ReplayWindow {
  std::optional<double> from_s;  // the seek: before it, nothing reaches the sinks
  std::optional<double> to_s;    // the replay ends there, as a run that ended there
};

// Checks `w` against a recording whose last moment is `end_s`. Throws std::invalid_argument
// with what to give instead: "--from -1: negative; ...", "--from 80 is after --to 60",
// "--to 300 is after the recording's end (148.2 s)".
void check_window(const ReplayWindow& w, double end_s);

// What the pacing waits on: the steady clock (a test gives its own).
class PaceClock {
 public:
  virtual ~PaceClock() = default;
  virtual std::chrono::steady_clock::time_point now() const = 0;
  virtual void sleep_until(std::chrono::steady_clock::time_point t) = 0;
};
PaceClock& steady_pace_clock();

// --realtime: the wall clock follows the recorded time from `from_s` on. The first time at or
// after from_s anchors the two clocks; a later recorded time t waits for the absolute wall time
// anchor + (t − t_anchor), so what the replay spends between two times is not added up (no
// drift), and a replay that falls behind catches up without sleeping. Earlier times, and times
// that do not advance, return at once.
class Pacer {
 public:
  explicit Pacer(double from_s = 0.0, PaceClock& clock = steady_pace_clock());
  void at(double t_s);

 private:
  double from_s_;
  PaceClock& clock_;
  std::optional<double> anchor_t_s_;
  std::chrono::steady_clock::time_point anchor_wall_;
  double last_t_s_ = 0.0;
};

// A sink that hands `inner` what is stamped at or after `from_s`, and what is on one of the
// `always` topics (a run's description and its end) whatever its stamp. It wants what `inner`
// wants, so a publisher builds the same messages with or without the gate.
class FromTimeGate final : public topics::Sink {
 public:
  FromTimeGate(std::shared_ptr<topics::Sink> inner, double from_s,
               std::vector<std::string> always = {});
  std::string name() const override { return inner_->name(); }
  bool wants(std::string_view topic) const override { return inner_->wants(topic); }
  void receive(const topics::Message& m) override;
  void close() override { inner_->close(); }

 private:
  std::shared_ptr<topics::Sink> inner_;
  topics::Time from_;
  std::vector<std::string> always_;
};

}  // namespace vergence::record
