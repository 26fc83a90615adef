// The headlink frames of a link as a channel of the stream: the channel's frame tap (every frame
// both ways, exactly as on the wire, nothing once it is removed), the frames as
// topics::HeadlinkFrame and back, their CDR, and link::FrameDecoder giving the messages again
// with their direction and host time — over an in-process serial line and classic CAN bus.
#include "vergence/robot/headlink_frames.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <memory>
#include <mutex>
#include <vector>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"
#include "vergence/link/decode.hpp"
#include "vergence/topics/cdr.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/inprocess.hpp"

namespace {

namespace robot = vergence::robot;
namespace topics = vergence::topics;
namespace transport = vergence::transport;
namespace link = vergence::link;
using namespace std::chrono_literals;

struct Tapped {
  transport::WireFrame::Direction direction;
  transport::WireFrame::Kind kind;
  std::uint32_t can_id;
  bool can_extended;
  std::vector<std::uint8_t> bytes;
  transport::SteadyClock::time_point host_time;
};

class Recorder {
 public:
  transport::FrameTap tap() {
    return [this](const transport::WireFrame& f) {
      std::lock_guard lock{mutex_};
      frames_.push_back({f.direction, f.kind, f.can_id, f.can_extended,
                         std::vector<std::uint8_t>(f.bytes.begin(), f.bytes.end()), f.host_time});
    };
  }
  std::vector<Tapped> frames() {
    std::lock_guard lock{mutex_};
    return frames_;
  }

 private:
  std::mutex mutex_;
  std::vector<Tapped> frames_;
};

// host (1) sends a Heartbeat to node 10; node 10 answers with a Hello.
void exchange(transport::MessageChannel& host, transport::MessageChannel& node) {
  headlink::Heartbeat hb;
  hb.seq = 7;
  ASSERT_EQ(host.send_message(hb, 10, 100ms), transport::IoStatus::ok);
  transport::ReceivedMessage m;
  ASSERT_EQ(node.receive(m, 1s), transport::IoStatus::ok);
  headlink::Hello hello;
  hello.node_id = 10;
  ASSERT_EQ(node.send_message(hello, headlink::kHostNodeId, 100ms), transport::IoStatus::ok);
  ASSERT_EQ(host.receive(m, 1s), transport::IoStatus::ok);
  EXPECT_EQ(m.message_id, static_cast<std::uint8_t>(headlink::MessageId::hello));
}

// The host's (1) and node 10's channels over an in-process serial line or classic CAN bus.
struct Link {
  std::shared_ptr<void> transports;
  std::unique_ptr<transport::MessageChannel> host, node;
};

Link serial_link() {
  auto pipe =
      std::make_shared<transport::InProcessStreamPair>(transport::make_in_process_stream_pair());
  Link l{pipe, transport::make_stream_channel(*pipe->a), nullptr};
  l.node = transport::make_stream_channel(*pipe->b, {.local_node = 10});
  return l;
}

Link can_link() {
  auto bus = std::make_shared<transport::InProcessFramePair>(
      transport::make_in_process_frame_pair({.max_payload = 8}));
  Link l{bus, transport::make_can_channel(*bus->a), nullptr};
  l.node = transport::make_can_channel(*bus->b, {.local_node = 10});
  return l;
}

TEST(FrameTap, AStreamChannelTapsEveryFrameBothWaysAsOnTheWire) {
  Link l = serial_link();
  auto& host = l.host;
  auto& node = l.node;
  Recorder r;
  const auto before = transport::SteadyClock::now();
  host->set_frame_tap(r.tap());
  exchange(*host, *node);
  const auto frames = r.frames();
  ASSERT_EQ(frames.size(), 2U);
  std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> want{};
  headlink::Heartbeat hb;
  hb.seq = 7;
  const auto sent = headlink::stream::encode_message(hb, headlink::kHostNodeId, 10, want);
  ASSERT_TRUE(sent.ok());
  EXPECT_EQ(frames[0].direction, transport::WireFrame::Direction::sent);
  EXPECT_EQ(frames[0].kind, transport::WireFrame::Kind::serial);
  EXPECT_EQ(frames[0].bytes, std::vector<std::uint8_t>(want.begin(), want.begin() + sent.value));
  headlink::Hello hello;
  hello.node_id = 10;
  const auto got = headlink::stream::encode_message(hello, 10, headlink::kHostNodeId, want);
  EXPECT_EQ(frames[1].direction, transport::WireFrame::Direction::received);
  EXPECT_EQ(frames[1].bytes, std::vector<std::uint8_t>(want.begin(), want.begin() + got.value))
      << "the frame as read, delimiter included";
  EXPECT_GE(frames[0].host_time, before);
  EXPECT_GE(frames[1].host_time, frames[0].host_time);
}

TEST(FrameTap, NothingIsTappedOnceTheTapIsRemoved) {
  Link l = serial_link();
  Recorder r;
  l.host->set_frame_tap(r.tap());
  l.host->set_frame_tap({});
  exchange(*l.host, *l.node);
  EXPECT_TRUE(r.frames().empty());
}

TEST(FrameTap, ACanChannelTapsEachFrameOfATransferWithItsIdentifier) {
  Link l = can_link();
  Recorder r;
  l.host->set_frame_tap(r.tap());
  exchange(*l.host, *l.node);
  const auto frames = r.frames();
  // A Hello does not fit one classic frame: a multi-frame transfer, each frame tapped.
  ASSERT_GE(frames.size(), 3U);
  EXPECT_EQ(frames[0].direction, transport::WireFrame::Direction::sent);
  EXPECT_EQ(frames[0].kind, transport::WireFrame::Kind::can_classic);
  EXPECT_TRUE(frames[0].can_extended);
  const auto id = headlink::can::unpack_id(frames[0].can_id);
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(id.value.id.source, headlink::kHostNodeId);
  EXPECT_EQ(id.value.id.destination, 10);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].direction, transport::WireFrame::Direction::received) << i;
    EXPECT_LE(frames[i].bytes.size(), 8U) << i;
  }
}

// Tap → message → CDR → message → decoder: the Heartbeat and the Hello again, with "tx"/"rx" and
// the host times since the epoch.
void round_trip(Link l) {
  Recorder r;
  const auto epoch = transport::SteadyClock::now();
  l.host->set_frame_tap(r.tap());
  exchange(*l.host, *l.node);
  std::vector<link::DecodedMessage> decoded;
  link::FrameDecoder decoder{[&](const link::DecodedMessage& m) { decoded.push_back(m); }};
  std::vector<double> stamps;
  for (const Tapped& t : r.frames()) {
    transport::WireFrame w{t.direction, t.kind, t.can_id, t.can_extended, t.bytes, t.host_time};
    const topics::HeadlinkFrame m = robot::headlink_frame_message(w, epoch);
    EXPECT_EQ(m.data, t.bytes);
    const auto bytes = topics::cdr_encode(m);
    topics::HeadlinkFrame back;
    ASSERT_NO_THROW(back = topics::cdr_decode<topics::HeadlinkFrame>(bytes));
    EXPECT_EQ(back.data, m.data);
    EXPECT_EQ(back.can_id, m.can_id);
    EXPECT_EQ(back.direction, m.direction);
    stamps.push_back(back.header.stamp.seconds());
    decoder.push(robot::wire_frame_of(back));
  }
  ASSERT_EQ(decoded.size(), 2U);
  EXPECT_EQ(decoded[0].message_id, static_cast<std::uint8_t>(headlink::MessageId::heartbeat));
  EXPECT_EQ(decoded[0].direction, transport::WireFrame::Direction::sent);
  EXPECT_NEAR(decoded[0].time_s, stamps.front(), 2e-6);
  EXPECT_EQ(decoded[1].message_id, static_cast<std::uint8_t>(headlink::MessageId::hello));
  EXPECT_EQ(decoded[1].direction, transport::WireFrame::Direction::received);
  EXPECT_EQ(decoded[1].source, 10);
  EXPECT_EQ(decoder.summary().errors.errors(), 0U);
  EXPECT_EQ(decoder.summary().frames, r.frames().size());
  const std::string text = link::describe_decoded(decoded[1], true);
  EXPECT_NE(text.find(") rx 10->1 Hello"), std::string::npos) << text;
  EXPECT_EQ(link::decoded_json(decoded[0], true)["direction"], "tx");
}

TEST(HeadlinkFrames, StreamFramesDecodeAgainAfterTheirCdr) {
  round_trip(serial_link());
}

TEST(HeadlinkFrames, CanFramesReassembleAgainAfterTheirCdr) {
  round_trip(can_link());
}

TEST(HeadlinkFrames, ACorruptFrameIsCountedNotDelivered) {
  std::size_t delivered = 0;
  link::FrameDecoder decoder{[&](const link::DecodedMessage&) { ++delivered; }};
  std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
  const auto n = headlink::stream::encode_message(headlink::Heartbeat{}, 1, 10, out);
  ASSERT_TRUE(n.ok());
  out[2] ^= 0x40;  // a flipped bit: the CRC no longer matches
  topics::HeadlinkFrame m;
  m.transport = topics::HeadlinkFrame::kSerial;
  m.data.assign(out.begin(), out.begin() + n.value);
  decoder.push(robot::wire_frame_of(m));
  EXPECT_EQ(delivered, 0U);
  EXPECT_EQ(decoder.summary().errors.errors(), 1U);
}

TEST(HeadlinkFrames, ThePublisherPutsFramesOnTheirTopicWithTheMetadataOfTheLink) {
  Link l = serial_link();
  auto& host = l.host;
  auto& node = l.node;
  class Collect final : public topics::Sink {
   public:
    std::string name() const override { return "collect"; }
    void receive(const topics::Message& m) override { messages.push_back(m); }
    std::vector<topics::Message> messages;
  };
  auto sink = std::make_shared<Collect>();
  {
    topics::Bus bus;
    bus.attach_inline(sink);
    {
      robot::HeadlinkFrameTap tap{*host, bus, transport::SteadyClock::now()};
      exchange(*host, *node);
    }
    exchange(*host, *node);  // the tap is gone
    bus.close();
  }
  std::vector<topics::Message> frames, statuses;
  for (const auto& m : sink->messages)
    (m.topic == topics::topic::kHeadlinkFrames ? frames : statuses).push_back(m);
  ASSERT_EQ(frames.size(), 2U);
  ASSERT_NE(frames[1].get<topics::HeadlinkFrame>(), nullptr);
  EXPECT_EQ(frames[1].get<topics::HeadlinkFrame>()->direction, topics::HeadlinkFrame::kNodeToHost);
  // And the head's status of them: the first frame makes one, the node's first frame (the
  // link is up) another.
  ASSERT_EQ(statuses.size(), 2U);
  EXPECT_EQ(statuses[0].topic, topics::topic::kHeadStatus);
  ASSERT_NE(statuses[1].get<topics::HeadStatus>(), nullptr);
  EXPECT_FALSE(statuses[0].get<topics::HeadStatus>()->link_up);
  EXPECT_TRUE(statuses[1].get<topics::HeadStatus>()->link_up);
  EXPECT_EQ(statuses[1].get<topics::HeadStatus>()->frames_received, 1U);
  headlink::Hello hello;
  hello.node_id = 10;
  hello.protocol_major = 1;
  hello.protocol_minor = 3;
  hello.schema_hash = 0xabcdef01;
  const auto meta = robot::headlink_channel_metadata(*host, hello);
  char hash[16];
  std::snprintf(hash, sizeof hash, "0x%08x", headlink::kSchemaHash);
  EXPECT_EQ(meta.at("schema_hash"), hash);
  EXPECT_EQ(meta.at("protocol_version"), std::to_string(headlink::kProtocolMajor) + "." +
                                             std::to_string(headlink::kProtocolMinor));
  EXPECT_EQ(meta.at("transport"), host->transport().name());
  EXPECT_EQ(meta.at("node_schema_hash"), "0xabcdef01");
  EXPECT_EQ(meta.at("node_protocol_version"), "1.3");
}

}  // namespace
