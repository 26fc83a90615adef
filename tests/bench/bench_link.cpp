// The host link's latency and throughput over the in-process links (CAN framing on the frame
// pair, stream framing on the stream pair) and a pty, against the scripted node of the tests:
//   BM_CommandToTelemetry  MoveAxis sent → Ack and the AxisStates reporting the new target seen
//   BM_TelemetryThroughput AxisStates sent by the node as fast as the link takes them, counted
//                          by a subscriber (items/s = messages/s)
#include <benchmark/benchmark.h>

#include <condition_variable>
#include <mutex>

#include "fake_node.hpp"
#include "vergence/link/client.hpp"
#include "vergence/transport/inprocess.hpp"
#include "vergence/transport/serial.hpp"

namespace {

using namespace vergence::link;
using namespace vergence::transport;
using namespace std::chrono_literals;

struct Bench {
  std::unique_ptr<FrameTransport> fa, fb;
  std::unique_ptr<StreamTransport> sa, sb;
  std::unique_ptr<MessageChannel> host, node;
};

Bench make(int kind) {
  Bench b;
  const ChannelOptions node_options{headlink::kDefaultHeadNodeId, false};
  if (kind == 0) {
    auto p = make_in_process_frame_pair();
    b.fa = std::move(p.a);
    b.fb = std::move(p.b);
    b.host = make_can_channel(*b.fa);
    b.node = make_can_channel(*b.fb, node_options);
  } else if (kind == 1) {
    auto p = make_in_process_stream_pair();
    b.sa = std::move(p.a);
    b.sb = std::move(p.b);
    b.host = make_stream_channel(*b.sa);
    b.node = make_stream_channel(*b.sb, node_options);
  } else {
    auto pty = open_pty();
    b.sa = SerialTransport::open(pty.slave_path);
    b.sb = std::move(pty.master);
    b.host = make_stream_channel(*b.sa);
    b.node = make_stream_channel(*b.sb, node_options);
  }
  return b;
}

const char* kind_name(int kind) {
  return kind == 0 ? "inproc-can-fd" : kind == 1 ? "inproc-stream" : "pty";
}

void BM_CommandToTelemetry(benchmark::State& state) {
  auto b = make(static_cast<int>(state.range(0)));
  testing::FakeNode::Config config;
  config.telemetry_on_move = true;
  testing::FakeNode node{*b.node, config};
  ClientOptions options;
  options.heartbeat_period = 100ms;
  options.time_sync_period = 10s;
  Client client{*b.host, options};
  std::mutex m;
  std::condition_variable cv;
  std::int32_t seen = -1;
  client.subscribe<headlink::AxisStates>([&](const headlink::AxisStates& s, const TelemetryMeta&) {
    std::lock_guard lock{m};
    seen = s.position[0];
    cv.notify_all();
  });
  client.connect();
  std::int32_t target = 0;
  for (auto _ : state) {
    ++target;
    client.move_axis(headlink::AxisId::pan, target);
    std::unique_lock lock{m};
    if (!cv.wait_for(lock, 2s, [&] { return seen == target; })) {
      state.SkipWithError("no telemetry for the command");
      break;
    }
  }
  state.SetLabel(kind_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CommandToTelemetry)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_TelemetryThroughput(benchmark::State& state) {
  auto b = make(static_cast<int>(state.range(0)));
  testing::FakeNode node{*b.node, {}};
  ClientOptions options;
  options.heartbeat_period = 100ms;
  options.time_sync_period = 10s;
  Client client{*b.host, options};
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t received = 0;
  client.subscribe<headlink::AxisStates>([&](const headlink::AxisStates&, const TelemetryMeta&) {
    std::lock_guard lock{m};
    ++received;
    cv.notify_all();
  });
  client.connect();
  constexpr int kBatch = 200;
  std::uint16_t seq = 0;
  for (auto _ : state) {
    std::uint64_t goal = 0;
    {
      std::lock_guard lock{m};
      goal = received + kBatch;
    }
    for (int i = 0; i < kBatch; ++i)
      node.send_axis_states(seq++);
    std::unique_lock lock{m};
    if (!cv.wait_for(lock, 5s, [&] { return received >= goal; })) {
      state.SkipWithError("telemetry lost");
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  const auto stats = client.stream_stats(headlink::MessageId::axis_states);
  state.counters["lost"] = static_cast<double>(stats.lost);
  state.SetLabel(kind_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_TelemetryThroughput)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
