// The emulator serves headlink on its in-process link exactly as the board's dispatcher does:
// Hello with the boot counter at every boot, commands and heartbeats as messages, telemetry
// with per-stream sequence numbers. Frames the link loses show as sequence gaps, a reset as a
// new Hello with the next boot counter.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "headlink/messages.hpp"
#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

struct Received {
  std::vector<headlink::Hello> hellos;
  std::vector<headlink::AxisStates> states;
  std::vector<headlink::Ack> acks;
};

// Runs, sending a Heartbeat message every 10 ms (unless silent), and collects what arrives.
void run(HilRig& rig, double seconds, Received& rx, bool heartbeats = true) {
  rig.send_heartbeats = false;  // heartbeats go over the link here
  static std::uint32_t seq = 0;
  const auto ticks = static_cast<std::uint64_t>(seconds * 1e4);
  for (std::uint64_t k = 0; k < ticks; ++k) {
    if (heartbeats && rig.emu->ticks() % 100 == 0) host_send(rig, headlink::Heartbeat{seq++});
    rig.emu->step();
    while (auto m = rig.emu->link().host_receive()) {
      headlink::dispatch(m->message_id, m->payload, [&](const auto& msg) {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, headlink::Hello>) rx.hellos.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::AxisStates>) rx.states.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::Ack>) rx.acks.push_back(msg);
      });
    }
  }
}

TEST(Headlink, HelloCarriesTheBootCounterAndAResetIncrementsIt) {
  EmulatorOptions options;
  options.faults.push_back(parse_fault_flag("reset,start_s=0.3"));
  HilRig rig(robot_at_zero(), options);
  Received rx;
  run(rig, 0.6, rx);
  ASSERT_EQ(rx.hellos.size(), 2U);
  EXPECT_EQ(rx.hellos[0].boot_counter, 1U);
  EXPECT_EQ(rx.hellos[1].boot_counter, 2U);  // kept in the simulated flash across the reset
  EXPECT_EQ(rx.hellos[0].schema_hash, headlink::kSchemaHash);
  EXPECT_EQ(rx.hellos[0].board_id, 2U);  // the emulator
  EXPECT_EQ(rig.firmware->boot_counter(), 2U);
}

TEST(Headlink, CommandsOverTheLinkMoveTheTrueAxis) {
  HilRig rig;
  Received rx;
  run(rig, 0.01, rx);
  host_send(rig, headlink::EnableAxes{7, 0x3F, true});
  run(rig, 0.01, rx);
  headlink::MoveAxis move{};
  move.tag = 8;
  move.axis = headlink::AxisId::pan;
  move.target = 400000;  // µrad
  host_send(rig, move);
  run(rig, 0.5, rx);
  ASSERT_GE(rx.acks.size(), 2U);
  for (const auto& a : rx.acks)
    EXPECT_EQ(a.code, headlink::AckCode::ok) << a.tag;
  EXPECT_NEAR(rig.angle(fw::AxisId::pan), 0.4, 0.002);
  ASSERT_FALSE(rx.states.empty());
  EXPECT_NEAR(rx.states.back().position[0], 400000, 2000);
}

TEST(Headlink, LostTelemetryShowsAsSequenceGapsThatMatchTheLinksCount) {
  EmulatorOptions options;
  options.faults.push_back(parse_fault_flag("frame_loss,probability=0.2,direction=node_to_host"));
  HilRig rig(robot_at_zero(), options);
  Received rx;
  run(rig, 1.0, rx);
  ASSERT_GT(rx.states.size(), 100U);
  std::uint64_t gaps = 0;
  for (std::size_t i = 1; i < rx.states.size(); ++i) {
    gaps += static_cast<std::uint16_t>(rx.states[i].seq - rx.states[i - 1].seq - 1U);
  }
  EXPECT_GT(gaps, 10U);
  // Every AxisStates frame the node sent is either received or counted as lost by the link.
  const std::uint64_t sent = static_cast<std::uint64_t>(rx.states.back().seq) + 1U;
  EXPECT_EQ(sent, rx.states.size() + gaps + rx.states.front().seq);
  EXPECT_GT(rig.emu->link().node_to_host_stats().lost, gaps);  // other messages were lost too
}

TEST(Headlink, HostSilenceOverTheLinkTripsTheWatchdog) {
  EmulatorOptions options;
  options.faults.push_back(parse_fault_flag("host_silence,start_s=0.2,direction=host_to_node"));
  HilRig rig(robot_at_zero(), options);
  Received rx;
  run(rig, 0.01, rx);
  host_send(rig, headlink::EnableAxes{1, 0x0F, true});
  run(rig, 0.1, rx);
  EXPECT_EQ(rig.status(fw::AxisId::pan).state, fw::DriveState::operating);
  run(rig, 0.3, rx);  // the heartbeats keep going but none arrives after 0.2 s
  EXPECT_NE(rig.status(fw::AxisId::pan).faults & fw::fault::heartbeat_lost, 0U);
  EXPECT_FALSE(fw::bridge_on(rig.status(fw::AxisId::pan).state));
  EXPECT_GT(rig.emu->link().host_to_node_stats().silenced, 5U);
}

}  // namespace
}  // namespace vergence::emulator::test
