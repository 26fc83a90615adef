// Runs inside the test VM (see scripts/vm/ and cases/t_can.sh): SocketCanTransport against the
// kernel's real CAN stack on vcan interfaces, with can-utils as the other node.
//   VERGENCE_VM_CAN_FD      an interface with MTU 72 (CAN FD), default vcan0
//   VERGENCE_VM_CAN_CLASSIC an interface with MTU 16 (classic CAN), default vcan1
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "vergence/transport/socketcan.hpp"

namespace vergence::transport {
namespace {

using namespace std::chrono_literals;

std::string env_or(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}
const std::string kFd = env_or("VERGENCE_VM_CAN_FD", "vcan0");
const std::string kClassic = env_or("VERGENCE_VM_CAN_CLASSIC", "vcan1");

CanFrame make_frame(std::uint32_t id, std::size_t size, bool extended = false, bool fd = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.fd = fd;
  f.size = static_cast<std::uint8_t>(size);
  for (std::size_t i = 0; i < size; ++i)
    f.data[i] = static_cast<std::uint8_t>(i * 7 + id);
  return f;
}

// Sends a raw error frame as a CAN driver would, so that the transport's decoding of real error
// frames from the kernel is exercised (vcan delivers them to sockets with an error filter).
void inject_error_frame(const std::string& interface, std::uint32_t error_class,
                        std::uint8_t controller_bits = 0) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(s, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | error_class;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller_bits;
  ASSERT_EQ(::write(s, &f, sizeof f), static_cast<long>(sizeof f)) << std::strerror(errno);
  ::close(s);
}

TEST(VmSocketCan, ClassicRoundTripWithKernelTimestamp) {
  auto a = SocketCanTransport::open(kClassic);
  auto b = SocketCanTransport::open(kClassic);
  EXPECT_FALSE(a->fd_enabled());
  EXPECT_EQ(a->max_payload(), 8U);
  const auto sent = make_frame(0x123, 8);
  ASSERT_EQ(a->send(sent, 1s), IoStatus::ok);
  CanFrame got;
  ASSERT_EQ(b->receive(got, 2s), IoStatus::ok);
  EXPECT_EQ(got.id, 0x123U);
  EXPECT_FALSE(got.extended);
  EXPECT_FALSE(got.fd);
  ASSERT_EQ(got.size, 8);
  EXPECT_TRUE(std::equal(got.data.begin(), got.data.begin() + 8, sent.data.begin()));
  // The kernel stamps the frame on receipt with CLOCK_REALTIME.
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  EXPECT_GT(got.rx_timestamp.count(), 0);
  EXPECT_LE(got.rx_timestamp, now);
  EXPECT_GT(got.rx_timestamp, now - 10s);
  EXPECT_EQ(a->stats().frames_sent, 1U);
  EXPECT_EQ(b->stats().frames_received, 1U);
}

TEST(VmSocketCan, FdFramesOnFdInterface) {
  auto a = SocketCanTransport::open(kFd);
  auto b = SocketCanTransport::open(kFd);
  ASSERT_TRUE(a->fd_enabled());
  EXPECT_EQ(a->max_payload(), 64U);
  auto sent = make_frame(0x1ABCDEF, 64, true, true);
  sent.bitrate_switch = true;
  ASSERT_EQ(a->send(sent, 1s), IoStatus::ok);
  CanFrame got;
  ASSERT_EQ(b->receive(got, 2s), IoStatus::ok);
  EXPECT_EQ(got.id, 0x1ABCDEFU);
  EXPECT_TRUE(got.extended);
  EXPECT_TRUE(got.fd);
  EXPECT_TRUE(got.bitrate_switch);
  ASSERT_EQ(got.size, 64);
  EXPECT_TRUE(std::equal(got.data.begin(), got.data.end(), sent.data.begin()));
  // Classic frames still pass on an FD interface.
  ASSERT_EQ(a->send(make_frame(0x10, 3), 1s), IoStatus::ok);
  ASSERT_EQ(b->receive(got, 2s), IoStatus::ok);
  EXPECT_FALSE(got.fd);
  EXPECT_EQ(got.size, 3);
}

TEST(VmSocketCan, FdCanBeTurnedOffAndIsRefusedOnClassic) {
  SocketCanOptions options;
  options.use_fd = false;
  auto off = SocketCanTransport::open(kFd, options);
  EXPECT_FALSE(off->fd_enabled());
  auto classic = SocketCanTransport::open(kClassic);
  EXPECT_EQ(classic->send(make_frame(0x20, 12, false, true), 100ms), IoStatus::error);
  EXPECT_NE(classic->last_error().find("classic CAN"), std::string::npos) << classic->last_error();
  EXPECT_EQ(classic->send(make_frame(0x20, 9), 100ms), IoStatus::error);
  EXPECT_EQ(classic->send(make_frame(0x800, 1), 100ms), IoStatus::error);  // > 11 bits
}

TEST(VmSocketCan, ReceiveFiltersPassOnlyMatchingIds) {
  SocketCanOptions options;
  options.filters = {{0x100, 0x700, false, false}};
  auto rx = SocketCanTransport::open(kClassic, options);
  auto tx = SocketCanTransport::open(kClassic);
  ASSERT_EQ(tx->send(make_frame(0x223, 1), 1s), IoStatus::ok);        // other id
  ASSERT_EQ(tx->send(make_frame(0x123, 1, true), 1s), IoStatus::ok);  // extended 0x123
  ASSERT_EQ(tx->send(make_frame(0x1FF, 2), 1s), IoStatus::ok);        // matches
  CanFrame got;
  ASSERT_EQ(rx->receive(got, 2s), IoStatus::ok);
  EXPECT_EQ(got.id, 0x1FFU);
  EXPECT_FALSE(got.extended);
  EXPECT_EQ(rx->receive(got, 50ms), IoStatus::timeout);
}

TEST(VmSocketCan, ErrorFramesReportBusOffAndRestart) {
  auto node = SocketCanTransport::open(kClassic);
  inject_error_frame(kClassic, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  inject_error_frame(kClassic, CAN_ERR_BUSOFF);
  CanFrame got;
  EXPECT_EQ(node->receive(got, 200ms), IoStatus::timeout);  // error frames are not data
  EXPECT_EQ(node->bus_state(), BusState::bus_off);
  const auto events = node->take_events();
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::bus_state);
  EXPECT_EQ(events[0].state, BusState::error_passive);
  EXPECT_EQ(events[1].kind, LinkEvent::Kind::bus_state);
  EXPECT_EQ(events[1].state, BusState::bus_off);
  EXPECT_EQ(node->stats().bus_off_count, 1U);
  EXPECT_EQ(node->stats().error_frames, 2U);
  // While bus-off nothing is sent, and the caller is told why.
  EXPECT_EQ(node->send(make_frame(0x42, 1), 100ms), IoStatus::bus_off);
  EXPECT_NE(node->last_error().find("restart"), std::string::npos);
  inject_error_frame(kClassic, CAN_ERR_RESTARTED);
  EXPECT_EQ(node->receive(got, 200ms), IoStatus::timeout);
  EXPECT_EQ(node->bus_state(), BusState::error_active);
  const auto after = node->take_events();
  ASSERT_EQ(after.size(), 1U);
  EXPECT_EQ(after[0].kind, LinkEvent::Kind::bus_restarted);
  EXPECT_EQ(node->send(make_frame(0x42, 1), 100ms), IoStatus::ok);
}

// A transport whose kernel queue is "full" for the first `full_writes` writes.
class FullQueueCan final : public SocketCanTransport {
 public:
  static std::unique_ptr<FullQueueCan> open(const std::string& interface, int full_writes) {
    auto base = SocketCanTransport::open(interface);
    // Take the bound socket over (dup: the base object closes its own descriptor).
    return std::unique_ptr<FullQueueCan>{
        new FullQueueCan{::dup(base->socket_fd()), interface, full_writes}};
  }
  int writes = 0;

 private:
  FullQueueCan(int fd, const std::string& interface, int full_writes)
      : SocketCanTransport{fd, interface, false}, full_writes_{full_writes} {}
  long sys_write(int fd, const void* buffer, std::size_t size) override {
    if (++writes <= full_writes_) {
      errno = ENOBUFS;
      return -1;
    }
    return SocketCanTransport::sys_write(fd, buffer, size);
  }
  int full_writes_;
};

TEST(VmSocketCan, FullTransmitQueueIsRetriedThenReported) {
  auto rx = SocketCanTransport::open(kClassic);
  auto busy = FullQueueCan::open(kClassic, 3);
  ASSERT_EQ(busy->send(make_frame(0x77, 4), 1s), IoStatus::ok);
  EXPECT_EQ(busy->writes, 4);
  EXPECT_EQ(busy->stats().tx_queue_full, 1U);
  CanFrame got;
  ASSERT_EQ(rx->receive(got, 2s), IoStatus::ok);
  EXPECT_EQ(got.id, 0x77U);

  auto stuck = FullQueueCan::open(kClassic, 1'000'000);
  EXPECT_EQ(stuck->send(make_frame(0x78, 4), 20ms), IoStatus::queue_full);
  EXPECT_EQ(stuck->stats().tx_dropped, 1U);
  EXPECT_NE(stuck->last_error().find("txqueuelen"), std::string::npos);
  EXPECT_EQ(rx->receive(got, 50ms), IoStatus::timeout);
}

// can-utils as the other node: cansend's frame arrives, candump sees ours in its log format.
TEST(VmSocketCan, CanUtilsPeer) {
  auto node = SocketCanTransport::open(kFd);
  ASSERT_EQ(std::system(("cansend " + kFd + " 18FF0042##1112233445566778899AABBCC").c_str()), 0);
  CanFrame got;
  ASSERT_EQ(node->receive(got, 2s), IoStatus::ok);
  EXPECT_EQ(got.id, 0x18FF0042U);
  EXPECT_TRUE(got.extended);
  EXPECT_TRUE(got.fd);
  EXPECT_TRUE(got.bitrate_switch);
  ASSERT_EQ(got.size, 12);
  EXPECT_EQ(got.data[0], 0x11);
  EXPECT_EQ(got.data[11], 0xCC);

  // candump starts asynchronously and gives no sign when it listens: resend until it has
  // logged a frame (bounded).
  const std::string log = "/tmp/candump.log";
  std::remove(log.c_str());
  ASSERT_EQ(std::system(("candump -L -n 1 " + kFd + " > " + log + " &").c_str()), 0);
  std::string line;
  for (int i = 0; i < 50 && line.empty(); ++i) {
    ASSERT_EQ(node->send(make_frame(0x321, 5), 1s), IoStatus::ok);
    std::this_thread::sleep_for(100ms);  // an external process, not our code, is waited for
    std::ifstream in{log};
    std::getline(in, line);
  }
  EXPECT_NE(line.find(kFd + " 321#"), std::string::npos) << line;
  EXPECT_NE(line.find(to_string(make_frame(0x321, 5)).substr(3)), std::string::npos) << line;
}

}  // namespace
}  // namespace vergence::transport
