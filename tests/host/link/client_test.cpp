// The client against a scripted node (fake_node.hpp) over the in-process links (CAN framing on
// the frame pair, stream framing on the stream pair and on a pty).
#include "vergence/link/client.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>

#include "fake_node.hpp"
#include "vergence/transport/inprocess.hpp"
#include "vergence/transport/serial.hpp"

namespace vergence::link {
namespace {

using namespace std::chrono_literals;
using testing::FakeNode;

// A host channel and a node channel joined by one kind of link.
struct Link {
  std::unique_ptr<transport::FrameTransport> frame_host, frame_node;
  std::unique_ptr<transport::StreamTransport> stream_host, stream_node;
  std::unique_ptr<transport::MessageChannel> host, node;
};

Link make_link(const std::string& kind) {
  Link l;
  const transport::ChannelOptions node_options{headlink::kDefaultHeadNodeId, false};
  if (kind == "can-classic" || kind == "can-fd") {
    auto pair = transport::make_in_process_frame_pair({.max_payload = kind == "can-fd" ? 64U : 8U});
    l.frame_host = std::move(pair.a);
    l.frame_node = std::move(pair.b);
    l.host = transport::make_can_channel(*l.frame_host);
    l.node = transport::make_can_channel(*l.frame_node, node_options);
  } else if (kind == "stream") {
    auto pair = transport::make_in_process_stream_pair();
    l.stream_host = std::move(pair.a);
    l.stream_node = std::move(pair.b);
    l.host = transport::make_stream_channel(*l.stream_host);
    l.node = transport::make_stream_channel(*l.stream_node, node_options);
  } else {  // pty
    auto pty = transport::open_pty();
    l.stream_host = transport::SerialTransport::open(pty.slave_path);
    l.stream_node = std::move(pty.master);
    l.host = transport::make_stream_channel(*l.stream_host);
    l.node = transport::make_stream_channel(*l.stream_node, node_options);
  }
  return l;
}

ClientOptions fast_options() {
  ClientOptions o;
  o.heartbeat_period = 5ms;
  o.time_sync_period = 20ms;
  o.hello_timeout = 2s;
  o.command_timeout = 2s;
  return o;
}

class ClientOverLinks : public ::testing::TestWithParam<std::string> {};

TEST_P(ClientOverLinks, HandshakeCommandsAndHeartbeat) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  client.connect();
  EXPECT_EQ(client.node_hello().firmware_minor, 2);
  EXPECT_EQ(client.node_hello().boot_counter, 7U);
  client.move_axis(headlink::AxisId::pan, 250'000, 1'000'000);
  EXPECT_EQ(node.last_move().target, 250'000);
  EXPECT_EQ(node.last_move().max_velocity, 1'000'000);
  const auto plan = client.saccade(headlink::kHeadAxes, {100, 200, 300, 300});
  EXPECT_EQ(plan.duration_us, 123'456U);
  client.quick_stop();
  EXPECT_EQ(node.quick_stops(), 1U);
  client.enable_axes(headlink::kHeadAxes, true);
  client.home_axes(headlink::kHeadAxes);
  client.set_velocity(headlink::AxisId::drive, 500'000);
  client.configure_telemetry(headlink::StreamId::axis_states, 200);
  client.fault_clear();
  client.param_save();
  // The heartbeat runs on its own: wait (bounded) until the node has seen several.
  for (int i = 0; i < 200 && node.heartbeats() < 5; ++i)
    std::this_thread::sleep_for(5ms);
  EXPECT_GE(node.heartbeats(), 5U);
}

TEST_P(ClientOverLinks, TelemetryGapsAreCounted) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::uint16_t> seqs;
  std::uint32_t lost = 0;
  client.subscribe<headlink::AxisStates>(
      [&](const headlink::AxisStates& s, const TelemetryMeta& meta) {
        std::lock_guard lock{m};
        seqs.push_back(s.seq);
        lost += meta.lost_before;
        cv.notify_all();
      });
  client.connect();
  for (int seq : {10, 11, 12, 15, 16, 20})
    node.send_axis_states(static_cast<std::uint16_t>(seq));
  std::unique_lock lock{m};
  ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return seqs.size() == 6; }));
  EXPECT_EQ(lost, 5U);
  const auto stats = client.stream_stats(headlink::MessageId::axis_states);
  EXPECT_EQ(stats.received, 6U);
  EXPECT_EQ(stats.lost, 5U);
  EXPECT_EQ(stats.gaps, 2U);
}

// A callback's captures may die right after unsubscribe() returns (link::first keeps them on its
// stack): unsubscribe() must wait for a delivery in progress. Before it did, the receiver thread
// went on in a dead frame, and `vergence head status` hung once in ~15 runs after an update.
TEST_P(ClientOverLinks, UnsubscribeWaitsForTheCallbackItInterrupts) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  std::mutex m;
  std::condition_variable cv;
  bool entered = false;
  std::atomic<bool> finished{false};
  std::atomic<int> calls{0};
  const int id = client.subscribe<headlink::AxisStates>(
      [&](const headlink::AxisStates&, const TelemetryMeta&) {
        if (calls++ > 0) return;
        {
          std::lock_guard lock{m};
          entered = true;
        }
        cv.notify_all();
        std::this_thread::sleep_for(100ms);  // still delivering when unsubscribe() is called
        finished = true;
      });
  client.connect();
  node.send_axis_states(1);
  {
    std::unique_lock lock{m};
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return entered; }));
  }
  client.unsubscribe(id);
  EXPECT_TRUE(finished) << "unsubscribe() returned while its callback was still running";
  const int after = calls;
  node.send_axis_states(2);
  node.send_axis_states(3);
  // A Hello round trip: both AxisStates were handled (or dropped) before its answer.
  client.request_hello(2s);
  EXPECT_EQ(calls, after) << "the callback ran after unsubscribe() returned";
}

TEST_P(ClientOverLinks, ACallbackMayUnsubscribeItself) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  std::mutex m;
  std::condition_variable cv;
  int calls = 0;
  int id = 0;
  id = client.subscribe<headlink::AxisStates>(
      [&](const headlink::AxisStates&, const TelemetryMeta&) {
        client.unsubscribe(id);  // on the receiver thread: must not wait for itself
        std::lock_guard lock{m};
        ++calls;
        cv.notify_all();
      });
  client.connect();
  node.send_axis_states(1);
  node.send_axis_states(2);
  client.request_hello(2s);
  std::unique_lock lock{m};
  ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return calls > 0; }));
  EXPECT_EQ(calls, 1);
}

TEST_P(ClientOverLinks, ParametersGetSetAndRefusals) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  client.connect();
  EXPECT_EQ(client.param_get(2).raw, 100U);
  EXPECT_EQ(client.param_set(2, headlink::ParamType::int32, 42).raw, 42U);
  EXPECT_EQ(client.param_get(2).raw, 42U);
  try {
    client.param_set(2, headlink::ParamType::float32, 0);
    FAIL();
  } catch (const ClientError& e) {
    EXPECT_EQ(e.kind(), ClientError::Kind::refused);
    EXPECT_NE(std::string{e.what()}.find("wrong_type"), std::string::npos) << e.what();
  }
  EXPECT_THROW(client.param_get(99), ClientError);
}

TEST_P(ClientOverLinks, TimeSyncEstimatesTheNodeClock) {
  auto link = make_link(GetParam());
  FakeNode::Config config;
  config.clock_offset_us = -1.5e6;
  config.clock_drift_ppm = 0;
  FakeNode node{*link.node, config};
  Client client{*link.host, fast_options()};
  client.connect();
  ASSERT_TRUE(client.wait_for_time_sync(5, 10s));
  const auto sync = client.clock_sync();
  const double host_now = static_cast<double>(transport::steady_us());
  // The in-process delays are tens of µs; over ptys and under sanitizers they are larger.
  EXPECT_NEAR(sync.node_from_host_us(host_now), node.node_clock_us(), 2'000.0);
}

TEST_P(ClientOverLinks, NodeResetIsDetectedAndTheSessionRestored) {
  auto link = make_link(GetParam());
  FakeNode node{*link.node, {}};
  Client client{*link.host, fast_options()};
  std::mutex m;
  std::condition_variable cv;
  std::uint32_t reset_boot_counter = 0;
  client.on_node_reset([&](const headlink::Hello& h) {
    std::lock_guard lock{m};
    reset_boot_counter = h.boot_counter;
    cv.notify_all();
  });
  client.connect();
  const auto hellos_before = node.hellos();
  node.reboot();
  {
    std::unique_lock lock{m};
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return reset_boot_counter != 0; }));
  }
  EXPECT_EQ(reset_boot_counter, 8U);
  EXPECT_EQ(client.node_resets(), 1U);
  EXPECT_EQ(client.node_hello().boot_counter, 8U);
  // The host answered the node's boot Hello, and commands work in the new session.
  for (int i = 0; i < 200 && node.hellos() == hellos_before; ++i)
    std::this_thread::sleep_for(5ms);
  EXPECT_GT(node.hellos(), hellos_before);
  client.move_axis(headlink::AxisId::elevation, -5);
  EXPECT_EQ(node.last_move().target, -5);
}

INSTANTIATE_TEST_SUITE_P(Links, ClientOverLinks,
                         ::testing::Values("can-classic", "can-fd", "stream", "pty"));

TEST(ClientHandshake, MajorVersionMismatchNamesBothVersions) {
  auto link = make_link("stream");
  FakeNode::Config config;
  config.version = {2, 1, 0x1234};
  FakeNode node{*link.node, config};
  Client client{*link.host, fast_options()};
  try {
    client.connect();
    FAIL();
  } catch (const ClientError& e) {
    EXPECT_EQ(e.kind(), ClientError::Kind::version_mismatch);
    const std::string text = e.what();
    EXPECT_NE(text.find("head controller speaks headlink 2.1"), std::string::npos) << text;
    EXPECT_NE(text.find("this host speaks 1.0"), std::string::npos) << text;
    EXPECT_NE(text.find("update"), std::string::npos) << text;
    EXPECT_NE(text.find("firmware 1.2.3"), std::string::npos) << text;
  }
}

TEST(ClientHandshake, SchemaMismatchIsItsOwnError) {
  auto link = make_link("can-fd");
  FakeNode::Config config;
  config.version.schema_hash ^= 0xDEADBEEF;
  FakeNode node{*link.node, config};
  Client client{*link.host, fast_options()};
  try {
    client.connect();
    FAIL();
  } catch (const ClientError& e) {
    EXPECT_EQ(e.kind(), ClientError::Kind::schema_mismatch);
    EXPECT_NE(std::string{e.what()}.find("catalogues differ"), std::string::npos) << e.what();
  }
}

TEST(ClientHandshake, OlderMinorVersionIsAccepted) {
  auto link = make_link("stream");
  FakeNode::Config config;
  config.version = {headlink::kProtocolMajor,
                    static_cast<std::uint8_t>(headlink::kProtocolMinor + 1), 0x99};
  FakeNode node{*link.node, config};
  Client client{*link.host, fast_options()};
  EXPECT_NO_THROW(client.connect());
}

TEST(ClientHandshake, SilentNodeTimesOutWithAHint) {
  auto link = make_link("can-classic");
  FakeNode::Config config;
  config.answer_hello = false;
  FakeNode node{*link.node, config};
  auto options = fast_options();
  options.hello_timeout = 100ms;
  Client client{*link.host, options};
  try {
    client.connect();
    FAIL();
  } catch (const ClientError& e) {
    EXPECT_EQ(e.kind(), ClientError::Kind::timeout);
    EXPECT_NE(std::string{e.what()}.find("node 10"), std::string::npos) << e.what();
  }
}

TEST(ClientCommands, RefusalSaysWhatToDo) {
  auto link = make_link("stream");
  FakeNode::Config config;
  config.move_reply = headlink::AckCode::not_homed;
  FakeNode node{*link.node, config};
  Client client{*link.host, fast_options()};
  client.connect();
  try {
    client.move_axis(headlink::AxisId::pan, 1);
    FAIL();
  } catch (const ClientError& e) {
    EXPECT_EQ(e.kind(), ClientError::Kind::refused);
    EXPECT_NE(std::string{e.what()}.find("vergence head home"), std::string::npos) << e.what();
  }
}

TEST(ClientCommands, NotConnectedIsAnError) {
  auto link = make_link("stream");
  Client client{*link.host, fast_options()};
  EXPECT_THROW(client.quick_stop(), ClientError);
}

}  // namespace
}  // namespace vergence::link
