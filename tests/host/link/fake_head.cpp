// A stand-in head controller for tests of `vergence head` (on the host over a pty, in the VM
// over SocketCAN and FunctionFS): FakeNode behind a real transport, with telemetry.
// usage: fake_head --pty | --can IFACE | --ffs DIR      (prints "ready <where>" when serving)
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "fake_node.hpp"
#include "vergence/transport/functionfs.hpp"
#include "vergence/transport/serial.hpp"
#include "vergence/transport/socketcan.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace vergence::link;
  using namespace vergence::transport;
  if (argc < 2) {
    std::fprintf(stderr, "usage: fake_head --pty | --can IFACE | --ffs DIR\n");
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const std::string mode = argv[1];
  try {
    std::unique_ptr<Transport> transport;
    std::unique_ptr<MessageChannel> channel;
    const ChannelOptions options{headlink::kDefaultHeadNodeId, false};
    std::string where;
    if (mode == "--pty") {
      auto pty = open_pty();
      where = pty.slave_path;
      channel = make_stream_channel(*pty.master, options);
      transport = std::move(pty.master);
    } else if (mode == "--can" && argc > 2) {
      auto can = SocketCanTransport::open(argv[2]);
      where = argv[2];
      channel = make_can_channel(*can, options);
      transport = std::move(can);
    } else if (mode == "--ffs" && argc > 2) {
      auto ffs = FunctionFsDevice::open(argv[2]);
      where = argv[2];
      channel = make_stream_channel(*ffs, options);
      transport = std::move(ffs);
    } else {
      std::fprintf(stderr, "fake_head: bad arguments\n");
      return 2;
    }
    testing::FakeNode::Config config;
    config.telemetry_period = std::chrono::milliseconds{20};
    testing::FakeNode node{*channel, config};
    std::printf("ready %s\n", where.c_str());
    std::fflush(stdout);
    while (g_stop == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds{50});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fake_head: %s\n", e.what());
    return 1;
  }
  return 0;
}
