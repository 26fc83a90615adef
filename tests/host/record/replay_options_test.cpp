// A replay's window, gate and pace: --from/--to refused with what to give instead, a gate that
// hands its sink only the window, and --realtime's pacing on a clock of the test's own (no
// timing in a test: the fake clock records where the pacer would sleep to).
#include "vergence/record/replay_options.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vergence::record {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string window_error(ReplayWindow w, double end_s) {
  try {
    check_window(w, end_s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayWindow, ATimeOutsideTheRecordingOrAnEmptyWindowIsRefusedWithWhatToGive) {
  EXPECT_EQ(window_error({}, 100.0), "");
  EXPECT_EQ(window_error({10.0, 60.0}, 100.0), "");
  EXPECT_EQ(window_error({60.0, 60.0}, 100.0), "") << "a window of one moment";
  EXPECT_EQ(window_error({std::nullopt, 100.0}, 100.0), "") << "up to the very end";
  EXPECT_EQ(window_error({-1.0, std::nullopt}, 100.0),
            "--from -1: expected seconds from the start of the recorded run (>= 0)");
  EXPECT_EQ(window_error({std::nullopt, -0.5}, 100.0),
            "--to -0.5: expected seconds from the start of the recorded run (>= 0)");
  EXPECT_EQ(window_error({80.0, 60.0}, 100.0),
            "--from 80 is after --to 60: the window would be empty");
  EXPECT_EQ(window_error({std::nullopt, 300.0}, 148.25),
            "--to 300 is after the recording's end (148.2 s): give a time within it");
  EXPECT_EQ(window_error({150.0, std::nullopt}, 148.25),
            "--from 150 is after the recording's end (148.2 s): give a time within it");
}

// A clock that only moves when told: sleep_until jumps to the deadline and notes it.
class FakeClock final : public PaceClock {
 public:
  Clock::time_point now() const override { return t; }
  void sleep_until(Clock::time_point d) override {
    sleeps.push_back(d - start);
    if (d > t) t = d;
  }
  Clock::time_point start{};
  Clock::time_point t{};
  std::vector<Clock::duration> sleeps;
};

TEST(Pacer, TheWallClockFollowsTheRecordedTimeFromFromOn) {
  FakeClock clock;
  Pacer pace{2.0, clock};
  pace.at(0.0);
  pace.at(1.0);
  EXPECT_TRUE(clock.sleeps.empty()) << "before --from: as fast as it goes";
  pace.at(2.0);  // the anchor: wall 0 is recorded 2.0
  EXPECT_TRUE(clock.sleeps.empty());
  pace.at(2.5);
  ASSERT_EQ(clock.sleeps.size(), 1U);
  EXPECT_EQ(clock.sleeps[0], 500ms);
  pace.at(2.5);  // no advance: no wait
  EXPECT_EQ(clock.sleeps.size(), 1U);
  // The replay's own work between two times is not added: the deadline is absolute.
  clock.t += 300ms;  // at wall 0.8 s
  pace.at(3.0);      // due at wall 1.0 s
  ASSERT_EQ(clock.sleeps.size(), 2U);
  EXPECT_EQ(clock.sleeps[1], 1000ms);
  // Behind (work took longer than the recorded interval): no sleep, and no catching up later.
  clock.t += 2s;  // at wall 3.0 s, recorded 3.5 was due at 1.5 s
  pace.at(3.5);
  EXPECT_EQ(clock.sleeps.size(), 2U);
  pace.at(6.0);  // due at wall 4.0 s
  ASSERT_EQ(clock.sleeps.size(), 3U);
  EXPECT_EQ(clock.sleeps[2], 4000ms);
}

TEST(Pacer, ManySmallStepsDoNotDrift) {
  FakeClock clock;
  Pacer pace{0.0, clock};
  for (int k = 0; k <= 1000; ++k) {
    pace.at(0.1 * k);
    clock.t += 1ms;  // each step's own work
  }
  ASSERT_FALSE(clock.sleeps.empty());
  const double last_s = std::chrono::duration<double>(clock.sleeps.back()).count();
  EXPECT_NEAR(last_s, 100.0, 1e-6) << "1000 steps of 0.1 s end at 100 s of wall time";
}

class Keep final : public topics::Sink {
 public:
  std::string name() const override { return "keep"; }
  bool wants(std::string_view topic) const override { return topic != "/no"; }
  void receive(const topics::Message& m) override { topics.push_back(m.topic); }
  void close() override { closed = true; }
  std::vector<std::string> topics;
  bool closed = false;
};

TEST(FromTimeGate, ItsSinkSeesTheWindowAndTheRunsDescription) {
  auto keep = std::make_shared<Keep>();
  FromTimeGate gate{keep, 5.0, {"/run/info"}};
  EXPECT_EQ(gate.name(), "keep");
  EXPECT_FALSE(gate.wants("/no")) << "wants what its sink wants";
  const auto at = [](const char* topic, double t_s) {
    topics::Message m;
    m.topic = topic;
    m.stamp = topics::Time::from_seconds(t_s);
    return m;
  };
  gate.receive(at("/run/info", 0.0));
  gate.receive(at("/early", 4.9));
  gate.receive(at("/on_time", 5.0));
  gate.receive(at("/late", 7.0));
  gate.close();
  EXPECT_EQ(keep->topics, (std::vector<std::string>{"/run/info", "/on_time", "/late"}));
  EXPECT_TRUE(keep->closed);
}

}  // namespace
}  // namespace vergence::record
