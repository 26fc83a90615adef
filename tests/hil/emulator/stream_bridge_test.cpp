// The emulator served on a real pty with headlink's stream framing, as vergence-hil --pty does:
// the host end (the pty's slave, opened like a serial device) receives Hello with the boot
// counter and AxisStates, and its EnableAxes/MoveAxis frames move the true axis. A corrupted
// frame from the host is rejected by the CRC and counted, never executed.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <future>
#include <thread>
#include <vector>

#include "headlink/messages.hpp"
#include "headlink/stream.hpp"
#include "hil_rig.hpp"
#include "vergence/emulator/stream_bridge.hpp"
#include "vergence/transport/serial.hpp"

namespace vergence::emulator::test {
namespace {

template <class M>
std::vector<std::uint8_t> frame(const M& m) {
  std::array<std::uint8_t, headlink::kMaxPayloadBytes> payload{};
  const auto n = headlink::encode(m, payload);
  EXPECT_TRUE(n.ok());
  std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
  const auto f = headlink::stream::encode_frame(
      static_cast<std::uint8_t>(M::kInfo.id), headlink::kHostNodeId, 10,
      std::span<const std::uint8_t>(payload.data(), n.value), out);
  EXPECT_TRUE(f.ok());
  return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(f.value)};
}

// vergence-hil --ffs after the USB gadget was unbound: every write of the bridge waited its
// timeout, the emulator fell behind the wall clock for good, and run_realtime() never left its
// catch-up loop to see SIGTERM's stop request (vm.kernel's usb case: "did not exit within 10 s").
TEST(RunRealtime, AStopEndsItEvenWhenTheEmulatorHasFallenBehind) {
  using namespace std::chrono_literals;
  HilRig rig;
  std::atomic<bool> stop{false};
  auto done = std::async(std::launch::async, [&] {
    // 1 ms per servo tick of 0.1 ms: ten times slower than the wall clock, never catching up.
    rig.emu->run_realtime(0.0, stop, [] { std::this_thread::sleep_for(1ms); });
  });
  // Three seconds in, the emulator is seconds behind: the old catch-up loop's pass then in
  // progress ran for tens of seconds more before it looked at the stop request.
  std::this_thread::sleep_for(3s);
  stop = true;
  if (done.wait_for(10s) != std::future_status::ready) {
    ADD_FAILURE() << "run_realtime() did not return within 10 s of the stop request";
    std::_Exit(1);  // the emulator thread cannot be joined; end the test process here
  }
  EXPECT_GT(rig.emu->ticks(), 0U);
}

TEST(StreamBridge, ServesHeadlinkOnAPty) {
  transport::Pty pty = transport::open_pty();
  auto host = transport::SerialTransport::open(pty.slave_path);
  HilRig rig;
  StreamBridge bridge(*pty.master, rig.emu->link(), 10);
  headlink::stream::Deframer host_deframer;
  std::vector<headlink::Hello> hellos;
  std::vector<headlink::AxisStates> states;
  std::uint32_t hb = 0;
  auto run = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 1e4); ++k) {
      if (rig.emu->ticks() % 100 == 0) {
        const auto f = frame(headlink::Heartbeat{hb++});
        ASSERT_EQ(host->write(f, std::chrono::milliseconds(100)).status, transport::IoStatus::ok);
      }
      rig.emu->step();
      bridge.pump(rig.emu->now_us());
      std::array<std::uint8_t, 4096> buf{};
      const auto r = host->read(buf, transport::Duration::zero());
      if (r.status != transport::IoStatus::ok) continue;
      host_deframer.push(std::span<const std::uint8_t>(buf.data(), r.bytes), 0,
                         [&](const headlink::Envelope& e) {
                           headlink::dispatch(e.message_id, e.payload, [&](const auto& m) {
                             using T = std::decay_t<decltype(m)>;
                             if constexpr (std::is_same_v<T, headlink::Hello>) hellos.push_back(m);
                             if constexpr (std::is_same_v<T, headlink::AxisStates>)
                               states.push_back(m);
                           });
                         });
    }
  };
  run(0.05);
  ASSERT_EQ(hellos.size(), 1U);
  EXPECT_EQ(hellos[0].boot_counter, 1U);
  // A corrupted MoveAxis: one bit flipped inside the frame. The CRC rejects it.
  headlink::MoveAxis move{};
  move.tag = 2;
  move.axis = headlink::AxisId::pan;
  move.target = 300000;
  auto bad = frame(move);
  bad[3] ^= 0x10;
  host->write(frame(headlink::EnableAxes{1, 0x3F, true}), std::chrono::milliseconds(100));
  host->write(bad, std::chrono::milliseconds(100));
  run(0.3);
  EXPECT_NEAR(rig.angle(fw::AxisId::pan), 0.0, 0.001);  // the corrupted move did nothing
  EXPECT_GE(bridge.deframe_counters().errors(), 1U);
  host->write(frame(move), std::chrono::milliseconds(100));
  run(0.4);
  EXPECT_NEAR(rig.angle(fw::AxisId::pan), 0.3, 0.002);
  ASSERT_GT(states.size(), 50U);
  EXPECT_NEAR(states.back().position[0], 300000, 2000);
  EXPECT_GT(bridge.frames_out(), 100U);
}

}  // namespace
}  // namespace vergence::emulator::test
