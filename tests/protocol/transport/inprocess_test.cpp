#include "vergence/transport/inprocess.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace vergence::transport {
namespace {

using namespace std::chrono_literals;

CanFrame frame(std::uint32_t id, std::size_t size) {
  CanFrame f;
  f.id = id;
  f.size = static_cast<std::uint8_t>(size);
  f.fd = size > 8;
  for (std::size_t i = 0; i < size; ++i)
    f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

TEST(InProcessFrames, DeliversInOrderBothWays) {
  auto [a, b] = make_in_process_frame_pair();
  ASSERT_EQ(a->send(frame(1, 8), 0ms), IoStatus::ok);
  ASSERT_EQ(a->send(frame(2, 64), 0ms), IoStatus::ok);
  ASSERT_EQ(b->send(frame(3, 1), 0ms), IoStatus::ok);
  CanFrame got;
  ASSERT_EQ(b->receive(got, 0ms), IoStatus::ok);
  EXPECT_EQ(got.id, 1U);
  ASSERT_EQ(b->receive(got, 0ms), IoStatus::ok);
  EXPECT_EQ(got.id, 2U);
  EXPECT_EQ(got.size, 64);
  EXPECT_EQ(got.data[63], static_cast<std::uint8_t>(2 + 63));
  EXPECT_EQ(b->receive(got, 0ms), IoStatus::timeout);  // no local echo
  ASSERT_EQ(a->receive(got, 0ms), IoStatus::ok);
  EXPECT_EQ(got.id, 3U);
  EXPECT_EQ(a->stats().frames_sent, 2U);
  EXPECT_EQ(b->stats().frames_received, 2U);
}

TEST(InProcessFrames, ClassicLinkRefusesLongFrames) {
  auto [a, b] = make_in_process_frame_pair({.max_payload = 8});
  EXPECT_EQ(a->max_payload(), 8U);
  EXPECT_EQ(a->send(frame(1, 12), 0ms), IoStatus::error);
  EXPECT_NE(a->last_error().find("max payload 8"), std::string::npos);
  CanFrame bad = frame(1, 9);
  EXPECT_EQ(a->send(bad, 0ms), IoStatus::error);
}

TEST(InProcessFrames, FullQueueIsReportedNotDropped) {
  auto [a, b] = make_in_process_frame_pair({.queue_frames = 2});
  EXPECT_EQ(a->send(frame(1, 1), 0ms), IoStatus::ok);
  EXPECT_EQ(a->send(frame(2, 1), 0ms), IoStatus::ok);
  EXPECT_EQ(a->send(frame(3, 1), 1ms), IoStatus::queue_full);
  EXPECT_EQ(a->stats().tx_queue_full, 1U);
  CanFrame got;
  ASSERT_EQ(b->receive(got, 0ms), IoStatus::ok);
  EXPECT_EQ(a->send(frame(3, 1), 0ms), IoStatus::ok);
}

TEST(InProcessFrames, ReceiveWakesWhenAFrameArrives) {
  auto [a, b] = make_in_process_frame_pair();
  std::thread sender{[&] { a->send(frame(9, 2), 1s); }};
  CanFrame got;
  EXPECT_EQ(b->receive(got, 10s), IoStatus::ok);
  EXPECT_EQ(got.id, 9U);
  sender.join();
}

TEST(InProcessFrames, ClosingOneEndDisconnectsTheOtherAfterDrain) {
  auto pair = make_in_process_frame_pair();
  ASSERT_EQ(pair.a->send(frame(5, 1), 0ms), IoStatus::ok);
  pair.a.reset();
  CanFrame got;
  EXPECT_EQ(pair.b->receive(got, 0ms), IoStatus::ok);
  EXPECT_EQ(pair.b->receive(got, 0ms), IoStatus::disconnected);
  EXPECT_EQ(pair.b->send(frame(6, 1), 0ms), IoStatus::disconnected);
}

TEST(InProcessStream, BytesArriveInOrderAcrossChunks) {
  auto [a, b] = make_in_process_stream_pair({.queue_bytes = 16});
  std::vector<std::uint8_t> data(100);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::uint8_t>(i);
  std::thread writer{[&] { EXPECT_EQ(a->write(data, 5s).status, IoStatus::ok); }};
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 7> buffer{};
  while (got.size() < data.size()) {
    const auto r = b->read(buffer, 5s);
    ASSERT_EQ(r.status, IoStatus::ok);
    got.insert(got.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  writer.join();
  EXPECT_EQ(got, data);
  EXPECT_EQ(a->stats().bytes_sent, 100U);
  EXPECT_EQ(b->stats().bytes_received, 100U);
}

TEST(InProcessStream, WriteTimesOutWithAPartialCount) {
  auto [a, b] = make_in_process_stream_pair({.queue_bytes = 4});
  const std::vector<std::uint8_t> data(10, 0x55);
  const auto r = a->write(data, 1ms);
  EXPECT_EQ(r.status, IoStatus::timeout);
  EXPECT_EQ(r.bytes, 4U);
  std::array<std::uint8_t, 4> buffer{};
  EXPECT_EQ(b->read(buffer, 0ms).bytes, 4U);
  EXPECT_EQ(b->read(buffer, 1ms).status, IoStatus::timeout);
}

TEST(InProcessStream, ClosedPeerIsReported) {
  auto pair = make_in_process_stream_pair();
  pair.b.reset();
  const std::array<std::uint8_t, 1> one{1};
  EXPECT_EQ(pair.a->write(one, 0ms).status, IoStatus::disconnected);
  std::array<std::uint8_t, 1> buffer{};
  EXPECT_EQ(pair.a->read(buffer, 0ms).status, IoStatus::disconnected);
}

}  // namespace
}  // namespace vergence::transport
