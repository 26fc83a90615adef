#include "vergence/transport/serial.hpp"

#include <gtest/gtest.h>
#include <termios.h>

#include <thread>

namespace vergence::transport {
namespace {

using namespace std::chrono_literals;

std::vector<std::uint8_t> read_exactly(StreamTransport& t, std::size_t n) {
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 256> buffer{};
  const Deadline deadline{5s};
  while (got.size() < n && !deadline.expired()) {
    const auto r = t.read(buffer, deadline.remaining());
    if (r.status != IoStatus::ok) break;
    got.insert(got.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  return got;
}

TEST(SerialPty, RawBytesBothWays) {
  auto pty = open_pty();
  auto line = SerialTransport::open(pty.slave_path);
  EXPECT_EQ(line->name(), "serial:" + pty.slave_path);
  // Every byte value passes unchanged: raw mode (no CR/LF translation, no echo, no ^C/^S).
  std::vector<std::uint8_t> all(256);
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(line->write(all, 1s).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*pty.master, all.size()), all);
  ASSERT_EQ(pty.master->write(all, 1s).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*line, all.size()), all);
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_EQ(pty.master->read(buffer, 10ms).status, IoStatus::timeout);  // nothing echoed back
}

TEST(SerialPty, LargeTransferWithConcurrentReader) {
  auto pty = open_pty();
  auto line = SerialTransport::open(pty.slave_path);
  std::vector<std::uint8_t> data(200'000);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i * 13);
  std::vector<std::uint8_t> got;
  std::thread reader{[&] {
    std::array<std::uint8_t, 4096> buffer{};
    while (got.size() < data.size()) {
      const auto r = pty.master->read(buffer, 5s);
      if (r.status != IoStatus::ok) return;
      got.insert(got.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    }
  }};
  EXPECT_EQ(line->write(data, 10s).status, IoStatus::ok);
  reader.join();
  EXPECT_EQ(got, data);
}

TEST(SerialPty, ReadTimesOut) {
  auto pty = open_pty();
  auto line = SerialTransport::open(pty.slave_path);
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_EQ(line->read(buffer, 5ms).status, IoStatus::timeout);
}

TEST(SerialPty, ClosingTheSlaveIsSeenAsDisconnect) {
  auto pty = open_pty();
  {
    auto line = SerialTransport::open(pty.slave_path);
    ASSERT_EQ(line->write(std::array<std::uint8_t, 1>{7}, 1s).status, IoStatus::ok);
  }
  std::array<std::uint8_t, 8> buffer{};
  const auto first = pty.master->read(buffer, 1s);
  ASSERT_EQ(first.status, IoStatus::ok);
  EXPECT_EQ(buffer[0], 7);
  EXPECT_EQ(pty.master->read(buffer, 1s).status, IoStatus::disconnected);
}

TEST(Serial, MissingDeviceNamesThePath) {
  try {
    SerialTransport::open("/dev/does-not-exist-vergence");
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_NE(std::string{e.what()}.find("/dev/does-not-exist-vergence"), std::string::npos);
  }
}

TEST(Serial, BaudRates) {
  EXPECT_EQ(baud_constant(115200), static_cast<unsigned>(B115200));
  EXPECT_EQ(baud_constant(1000000), static_cast<unsigned>(B1000000));
  try {
    baud_constant(12345);
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_NE(std::string{e.what()}.find("12345"), std::string::npos);
  }
}

}  // namespace
}  // namespace vergence::transport
