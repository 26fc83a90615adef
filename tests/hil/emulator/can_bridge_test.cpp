// The emulator on a CAN bus, as vergence-hil --can does: the host's headlink CAN transfers
// (classic 8-byte frames or CAN FD) reach the firmware core and its answers come back from the
// node's id; transfers addressed to another node are not the emulator's. (The same bridge on a
// real vcan interface runs in the VM tests, tests/vm/cases/t_can.sh.)
#include "vergence/emulator/can_bridge.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <type_traits>
#include <vector>

#include "headlink/messages.hpp"
#include "hil_rig.hpp"
#include "vergence/transport/inprocess.hpp"

namespace vergence::emulator::test {
namespace {

struct Received {
  std::vector<headlink::Hello> hellos;
  std::vector<headlink::Ack> acks;
  std::vector<headlink::BootAck> boot_acks;
  std::vector<std::uint8_t> sources;
};

class CanBridgeTest : public ::testing::TestWithParam<std::size_t> {
 protected:
  CanBridgeTest()
      : pair_(transport::make_in_process_frame_pair(
            transport::InProcessOptions{GetParam(), 1024, 1 << 20})),
        host_(transport::make_can_channel(*pair_.a)),
        bridge_(*pair_.b, rig_.emu->link(), 10) {}

  template <class M>
  void send(const M& m, std::uint8_t destination = 10) {
    ASSERT_EQ(host_->send_message(m, destination, std::chrono::milliseconds(5)),
              transport::IoStatus::ok);
  }
  void run(double seconds) {
    rig_.send_heartbeats = true;
    const auto ticks = static_cast<std::uint64_t>(seconds * 1e4);
    for (std::uint64_t k = 0; k < ticks; ++k) {
      rig_.run(1e-4);
      bridge_.pump();
      transport::ReceivedMessage m;
      while (host_->receive(m, transport::Duration::zero()) == transport::IoStatus::ok) {
        rx_.sources.push_back(m.source);
        headlink::dispatch(m.message_id, m.payload, [&](const auto& msg) {
          using T = std::decay_t<decltype(msg)>;
          if constexpr (std::is_same_v<T, headlink::Hello>) rx_.hellos.push_back(msg);
          if constexpr (std::is_same_v<T, headlink::Ack>) rx_.acks.push_back(msg);
          if constexpr (std::is_same_v<T, headlink::BootAck>) rx_.boot_acks.push_back(msg);
        });
      }
    }
  }

  HilRig rig_;
  transport::InProcessFramePair pair_;
  std::unique_ptr<transport::MessageChannel> host_;
  CanBridge bridge_;
  Received rx_;
};

TEST_P(CanBridgeTest, CommandsReachTheCoreAndAnswersComeFromTheNode) {
  run(0.01);
  ASSERT_EQ(rx_.hellos.size(), 1u);  // at boot
  send(headlink::Hello{});
  run(0.01);
  ASSERT_EQ(rx_.hellos.size(), 2u);
  EXPECT_EQ(rx_.hellos[1].node_id, 10);
  send(headlink::EnableAxes{7, 0x3F, true});
  headlink::MoveAxis move{};
  move.tag = 8;
  move.axis = headlink::AxisId::pan;
  move.target = 300000;  // µrad
  run(0.01);
  send(move);
  run(0.5);
  for (const int tag : {7, 8}) {
    const auto it = std::find_if(rx_.acks.begin(), rx_.acks.end(),
                                 [&](const headlink::Ack& a) { return a.tag == tag; });
    ASSERT_NE(it, rx_.acks.end()) << "no Ack for tag " << tag;
    EXPECT_EQ(it->code, headlink::AckCode::ok) << tag;
  }
  EXPECT_NEAR(rig_.angle(fw::AxisId::pan), 0.3, 0.002);
  for (auto s : rx_.sources)
    EXPECT_EQ(s, 10);
  EXPECT_GT(bridge_.messages_out(), 10u);
  EXPECT_EQ(bridge_.write_failures(), 0u);
}

TEST_P(CanBridgeTest, ALongBootStepCrossesInSeveralFramesAndOtherNodesTrafficIsIgnored) {
  run(0.01);
  headlink::BootWrite w;  // 135-byte payload: many classic frames, three FD ones
  w.tag = 21;
  std::vector<std::uint8_t> data(headlink::kBootChunkBytes, 0xA5);
  w.data.assign(data);
  send(w);
  headlink::MoveAxis other{};
  other.tag = 22;
  send(other, 11);  // for node 11
  run(0.01);
  ASSERT_EQ(rx_.boot_acks.size(), 1u);
  EXPECT_EQ(rx_.boot_acks[0].tag, 21);
  EXPECT_EQ(rx_.boot_acks[0].error, headlink::BootError::not_in_bootloader);
  EXPECT_TRUE(rx_.acks.empty());  // node 11's MoveAxis was not answered by node 10
  EXPECT_EQ(bridge_.messages_in(), 1u);
}

INSTANTIATE_TEST_SUITE_P(ClassicAndFd, CanBridgeTest, ::testing::Values(8, 64),
                         [](const auto& p) { return p.param == 8 ? "Classic" : "Fd"; });

}  // namespace
}  // namespace vergence::emulator::test
