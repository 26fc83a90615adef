#include "vergence/transport/transport.hpp"

#include <gtest/gtest.h>

namespace vergence::transport {
namespace {

TEST(CanFrameSizes, ValidFdLengths) {
  for (std::size_t n = 0; n <= 8; ++n)
    EXPECT_TRUE(is_valid_fd_size(n)) << n;
  for (std::size_t n : {12U, 16U, 20U, 24U, 32U, 48U, 64U})
    EXPECT_TRUE(is_valid_fd_size(n)) << n;
  for (std::size_t n : {9U, 11U, 13U, 33U, 63U, 65U})
    EXPECT_FALSE(is_valid_fd_size(n)) << n;
}

TEST(CanFrameSizes, FdSizeRoundsUpToTheNextValidLength) {
  EXPECT_EQ(fd_size_for(0), 0U);
  EXPECT_EQ(fd_size_for(8), 8U);
  EXPECT_EQ(fd_size_for(9), 12U);
  EXPECT_EQ(fd_size_for(13), 16U);
  EXPECT_EQ(fd_size_for(33), 48U);
  EXPECT_EQ(fd_size_for(49), 64U);
  EXPECT_EQ(fd_size_for(64), 64U);
}

TEST(CanFrameText, MatchesCandumpNotation) {
  CanFrame f;
  f.id = 0x123;
  f.size = 2;
  f.data[0] = 0xAB;
  f.data[1] = 0x01;
  EXPECT_EQ(to_string(f), "123#AB01");
  f.extended = true;
  f.id = 0x1ABCDEF;
  f.fd = true;
  f.bitrate_switch = true;
  EXPECT_EQ(to_string(f), "01ABCDEF##1AB01");
}

TEST(DeadlineTest, PollMillisecondsRoundUp) {
  const Deadline d{std::chrono::microseconds{10}};
  // 10 µs left (or less): still at least 1 ms to poll, never 0 while time remains; 0 once past.
  const int ms = d.poll_ms();
  EXPECT_TRUE(ms == 1 || (ms == 0 && d.expired()));
  const Deadline past{std::chrono::milliseconds{-5}};
  EXPECT_TRUE(past.expired());
  EXPECT_EQ(past.poll_ms(), 0);
  const Deadline long_one{std::chrono::seconds{3}};
  EXPECT_GT(long_one.poll_ms(), 2900);
  EXPECT_LE(long_one.poll_ms(), 3000);
}

TEST(StatusText, EveryStatusHasAName) {
  EXPECT_STREQ(to_string(IoStatus::queue_full), "transmit queue full");
  EXPECT_STREQ(to_string(IoStatus::bus_off), "bus-off");
  EXPECT_STREQ(to_string(BusState::error_passive), "error-passive");
  EXPECT_STREQ(to_string(LinkEvent::Kind::reconnected), "reconnected");
}

}  // namespace
}  // namespace vergence::transport
