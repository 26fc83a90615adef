// The framing-agnostic seams: a message sent through headlink::send over either framing
// arrives at the other end as the same (id, payload, source, destination) and dispatches to
// the same struct.
#include "headlink/link.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace headlink {
namespace {

struct CanBus final : can::FrameSink {
  std::vector<can::Frame> frames;
  bool full = false;
  bool send_frame(const can::Frame& f) override {
    if (full) return false;
    frames.push_back(f);
    return true;
  }
};

struct Wire final : stream::ByteSink {
  std::vector<std::uint8_t> bytes;
  bool write(std::span<const std::uint8_t> b) override {
    bytes.insert(bytes.end(), b.begin(), b.end());
    return true;
  }
};

struct SaccadeSeen {
  Saccade* out;
  void operator()(const Saccade& s) const { *out = s; }
  void operator()(const auto& /*other*/) const { ADD_FAILURE() << "wrong message"; }
};

Saccade example() {
  Saccade s;
  s.tag = 9;
  s.axis_mask = kHeadAxes;
  s.target = {100000, -50000, 30000, 30000};
  return s;
}

TEST(Link, OverCanBothMtus) {
  for (const std::size_t mtu : {can::kClassicMtu, can::kFdMtu}) {
    CanBus bus;
    can::Transmitter tx(bus, kHostNodeId, mtu);
    ASSERT_EQ(send(tx, example(), kDefaultHeadNodeId), Error::ok);
    ASSERT_EQ(bus.frames.size(), can::frame_count(max_payload_size<Saccade>(), mtu));
    can::Reassembler<2> rx({kDefaultHeadNodeId, false, 1000});
    Saccade got;
    for (const auto& f : bus.frames) {
      const auto r = rx.push(f, 5);
      ASSERT_EQ(r.error, Error::ok);
      if (!r.complete) continue;
      EXPECT_EQ(r.transfer.source, kHostNodeId);
      EXPECT_EQ(r.transfer.destination, kDefaultHeadNodeId);
      EXPECT_EQ(r.priority, can::Priority::fast);
      EXPECT_EQ(dispatch(r.transfer.message_id, r.transfer.payload, SaccadeSeen{&got}), Error::ok);
    }
    EXPECT_EQ(got, example());
  }
}

TEST(Link, OverStream) {
  Wire wire;
  stream::Transmitter tx(wire, kDefaultHeadNodeId);
  ASSERT_EQ(send(tx, example(), kHostNodeId), Error::ok);
  stream::Deframer rx;
  Saccade got;
  EXPECT_EQ(rx.push(wire.bytes, 0,
                    [&](const Envelope& e) {
                      EXPECT_EQ(e.source, kDefaultHeadNodeId);
                      EXPECT_EQ(dispatch(e.message_id, e.payload, SaccadeSeen{&got}), Error::ok);
                    }),
            1U);
  EXPECT_EQ(got, example());
}

TEST(Link, FullQueueIsReported) {
  CanBus bus;
  bus.full = true;
  can::Transmitter tx(bus, kHostNodeId);
  EXPECT_EQ(send(tx, Heartbeat{}, kDefaultHeadNodeId), Error::no_capacity);
}

}  // namespace
}  // namespace headlink
