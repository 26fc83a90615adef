// The link faults of faults.hpp against the firmware core's reactions, over the in-process link
// (messages as a framing layer delivers them). What a user relies on: a damaged frame is never
// executed, and whatever the link does, nothing is lost silently — every frame that does not
// arrive is counted by the link, and telemetry shows it in its sequence numbers; a delay or an
// outage longer than the heartbeat timeout stops the axes (heartbeat_lost), a shorter one does
// not; duplicated commands do no harm (a move to the same target is the same move).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <type_traits>
#include <vector>

#include "headlink/messages.hpp"
#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

struct Received {
  std::vector<headlink::AxisStates> states;
  std::vector<headlink::Ack> acks;
  std::vector<headlink::ParamValue> params;
};

// Steps the emulator, sending a Heartbeat message every 10 ms over the link, collecting replies.
void run(HilRig& rig, double seconds, Received& rx, bool heartbeats = true) {
  rig.send_heartbeats = false;
  static std::uint32_t seq = 0;
  const auto ticks = static_cast<std::uint64_t>(seconds * 1e4);
  for (std::uint64_t k = 0; k < ticks; ++k) {
    if (heartbeats && rig.emu->ticks() % 100 == 0) host_send(rig, headlink::Heartbeat{seq++});
    rig.emu->step();
    while (auto m = rig.emu->link().host_receive()) {
      headlink::dispatch(m->message_id, m->payload, [&](const auto& msg) {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, headlink::AxisStates>) rx.states.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::Ack>) rx.acks.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::ParamValue>) rx.params.push_back(msg);
      });
    }
  }
}

EmulatorOptions with_fault(const char* flag) {
  EmulatorOptions o;
  o.faults.push_back(parse_fault_flag(flag));
  return o;
}

bool heartbeat_lost(HilRig& rig) {
  return (rig.status(fw::AxisId::pan).faults & fw::fault::heartbeat_lost) != 0;
}

TEST(LinkFaults, CorruptCommandsAreNeverExecutedAndEveryOneIsAccountedFor) {
  HilRig rig(robot_at_zero(), with_fault("corruption,probability=0.3,direction=host_to_node"));
  Received rx;
  run(rig, 0.01, rx, false);
  constexpr int kRequests = 200;
  for (int i = 0; i < kRequests; ++i) {
    headlink::ParamGet g;
    g.tag = static_cast<std::uint16_t>(1000 + i);
    g.param_id = 0x0001;
    host_send(rig, g);
    run(rig, 0.001, rx, false);
  }
  run(rig, 0.01, rx, false);
  const auto& stats = rig.emu->link().host_to_node_stats();
  EXPECT_GT(stats.corrupt, 30u);
  // Each request either reached the node (and was answered once) or was rejected as corrupt.
  std::set<std::uint16_t> answered;
  for (const auto& p : rx.params)
    answered.insert(p.tag);
  EXPECT_EQ(answered.size(), rx.params.size());  // no answer twice
  const std::uint64_t corrupt_requests = kRequests - answered.size();
  EXPECT_LE(corrupt_requests, stats.corrupt);
  EXPECT_EQ(stats.sent, stats.delivered + stats.corrupt);
}

TEST(LinkFaults, DuplicatedCommandsAreAnsweredTwiceAndMoveTheAxisOnce) {
  HilRig rig(robot_at_zero(), with_fault("duplication,probability=1,direction=host_to_node"));
  Received rx;
  run(rig, 0.01, rx);
  host_send(rig, headlink::EnableAxes{7, 0x3F, true});
  run(rig, 0.01, rx);
  headlink::MoveAxis move{};
  move.tag = 8;
  move.axis = headlink::AxisId::pan;
  move.target = 250000;
  host_send(rig, move);
  run(rig, 0.6, rx);
  const auto acks_for_8 =
      std::count_if(rx.acks.begin(), rx.acks.end(), [](const auto& a) { return a.tag == 8; });
  EXPECT_EQ(acks_for_8, 2);
  for (const auto& a : rx.acks) {
    // The copy of EnableAxes may find the enable still in progress: refused as busy, harmless.
    if (a.tag == 7 && a.code == headlink::AckCode::busy) continue;
    EXPECT_EQ(a.code, headlink::AckCode::ok) << a.tag;
  }
  EXPECT_EQ(rig.status(fw::AxisId::pan).state, fw::DriveState::operating);
  EXPECT_NEAR(rig.angle(fw::AxisId::pan), 0.25, 0.002);
  EXPECT_GT(rig.emu->link().host_to_node_stats().duplicated, 50u);
  EXPECT_FALSE(heartbeat_lost(rig));
}

TEST(LinkFaults, DuplicatedAndReorderedTelemetryShowsInItsSequenceNumbers) {
  EmulatorOptions options;
  options.faults.push_back(parse_fault_flag("duplication,probability=0.1,direction=node_to_host"));
  options.faults.push_back(parse_fault_flag("reorder,probability=0.1,direction=node_to_host"));
  HilRig rig(robot_at_zero(), options);
  Received rx;
  run(rig, 1.0, rx);
  ASSERT_GT(rx.states.size(), 100u);
  std::map<std::uint16_t, int> copies;
  for (const auto& st : rx.states)
    ++copies[st.seq];
  int extra = 0;
  for (const auto& [seq, n] : copies)
    extra += n - 1;
  EXPECT_GT(extra, 3);  // a duplicate repeats a sequence number: the host counts it stale
  EXPECT_GT(rig.emu->link().node_to_host_stats().reordered, 20u);
  // Nothing lost: every sequence number from the first to the last arrived at least once.
  const std::uint16_t first = rx.states.front().seq;
  const std::uint16_t last = std::max_element(copies.begin(), copies.end(), [](auto& a, auto& b) {
                               return a.first < b.first;
                             })->first;
  EXPECT_EQ(copies.size(), static_cast<std::size_t>(last - first + 1));
  EXPECT_FALSE(heartbeat_lost(rig));
}

TEST(LinkFaults, ADelayShorterThanTheHeartbeatTimeoutIsToleratedALongerOneStopsTheAxes) {
  {
    HilRig rig(robot_at_zero(), with_fault("delay,delay_s=0.03,jitter_s=0.02,start_s=0.2"));
    Received rx;
    run(rig, 0.01, rx);
    host_send(rig, headlink::EnableAxes{1, 0x0F, true});
    run(rig, 0.6, rx);
    EXPECT_FALSE(heartbeat_lost(rig));
    EXPECT_EQ(rig.status(fw::AxisId::pan).state, fw::DriveState::operating);
  }
  {
    HilRig rig(robot_at_zero(),
               with_fault("delay,delay_s=0.25,start_s=0.2,direction=host_to_node"));
    Received rx;
    run(rig, 0.01, rx);
    host_send(rig, headlink::EnableAxes{1, 0x0F, true});
    run(rig, 0.6, rx);
    EXPECT_TRUE(heartbeat_lost(rig));  // 250 ms without a heartbeat when the delay began
    EXPECT_FALSE(fw::bridge_on(rig.status(fw::AxisId::pan).state));
  }
}

TEST(LinkFaults, ABusOffPeriodStopsTheAxesAndShowsAsATelemetryGapCountedByTheLink) {
  HilRig rig(robot_at_zero(), with_fault("bus_off,start_s=0.3,duration_s=0.3"));
  Received rx;
  run(rig, 0.01, rx);
  host_send(rig, headlink::EnableAxes{1, 0x0F, true});
  run(rig, 0.25, rx);
  EXPECT_EQ(rig.status(fw::AxisId::pan).state, fw::DriveState::operating);
  const std::size_t before = rx.states.size();
  run(rig, 0.6, rx);
  EXPECT_TRUE(heartbeat_lost(rig));
  EXPECT_FALSE(fw::bridge_on(rig.status(fw::AxisId::pan).state));
  // Telemetry came back after the outage with the numbers it missed skipped, not reused.
  ASSERT_GT(rx.states.size(), before + 10);
  std::uint32_t largest_gap = 0;
  for (std::size_t i = 1; i < rx.states.size(); ++i) {
    largest_gap = std::max<std::uint32_t>(
        largest_gap, static_cast<std::uint16_t>(rx.states[i].seq - rx.states[i - 1].seq));
  }
  const auto& node_stats = rig.emu->link().node_to_host_stats();
  EXPECT_GT(node_stats.bus_off, 0u);
  EXPECT_GT(largest_gap, 5u);
  EXPECT_GT(rig.emu->link().host_to_node_stats().bus_off, 20u);  // the host's heartbeats
}

}  // namespace
}  // namespace vergence::emulator::test
