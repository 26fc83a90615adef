#include "vergence/robot/headlink_frames.hpp"

#include <cstdio>
#include <memory>
#include <mutex>

#include "vergence/robot/head_status.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::robot {

namespace {

using Kind = transport::WireFrame::Kind;

std::uint8_t transport_code(Kind kind) {
  switch (kind) {
    case Kind::can_classic:
      return topics::HeadlinkFrame::kCanClassic;
    case Kind::can_fd:
      return topics::HeadlinkFrame::kCanFd;
    case Kind::serial:
      return topics::HeadlinkFrame::kSerial;
    case Kind::usb:
      return topics::HeadlinkFrame::kUsb;
  }
  return topics::HeadlinkFrame::kSerial;
}

Kind kind_of(std::uint8_t code) {
  switch (code) {
    case topics::HeadlinkFrame::kCanClassic:
      return Kind::can_classic;
    case topics::HeadlinkFrame::kCanFd:
      return Kind::can_fd;
    case topics::HeadlinkFrame::kUsb:
      return Kind::usb;
    default:
      return Kind::serial;
  }
}

std::string version_text(unsigned major, unsigned minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

std::string hash_text(std::uint32_t hash) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", hash);
  return text;
}

}  // namespace

topics::HeadlinkFrame headlink_frame_message(const transport::WireFrame& frame,
                                             std::chrono::steady_clock::time_point epoch) {
  topics::HeadlinkFrame m;
  m.header.stamp =
      topics::Time::from_seconds(std::chrono::duration<double>(frame.host_time - epoch).count());
  m.direction = frame.direction == transport::WireFrame::Direction::sent
                    ? topics::HeadlinkFrame::kHostToNode
                    : topics::HeadlinkFrame::kNodeToHost;
  m.transport = transport_code(frame.kind);
  m.can_id = frame.can_id;
  m.can_extended = frame.can_extended;
  m.data.assign(frame.bytes.begin(), frame.bytes.end());
  return m;
}

transport::WireFrame wire_frame_of(const topics::HeadlinkFrame& message) {
  transport::WireFrame w;
  w.direction = message.direction == topics::HeadlinkFrame::kHostToNode
                    ? transport::WireFrame::Direction::sent
                    : transport::WireFrame::Direction::received;
  w.kind = kind_of(message.transport);
  w.can_id = message.can_id;
  w.can_extended = message.can_extended;
  w.bytes = message.data;
  w.host_time =
      std::chrono::steady_clock::time_point{std::chrono::seconds{message.header.stamp.sec} +
                                            std::chrono::nanoseconds{message.header.stamp.nanosec}};
  return w;
}

std::map<std::string, std::string> headlink_channel_metadata(
    transport::MessageChannel& channel, const std::optional<headlink::Hello>& node) {
  std::map<std::string, std::string> m{
      {"schema_hash", hash_text(headlink::kSchemaHash)},
      {"protocol_version", version_text(headlink::kProtocolMajor, headlink::kProtocolMinor)},
      {"transport", channel.transport().name()},
      {"host_node", std::to_string(channel.local_node())},
      {"clock", "host steady clock, s since the run or the monitor started"}};
  if (node) {
    m["node"] = std::to_string(node->node_id);
    m["node_schema_hash"] = hash_text(node->schema_hash);
    m["node_protocol_version"] = version_text(node->protocol_major, node->protocol_minor);
    m["node_firmware"] = std::to_string(node->firmware_major) + "." +
                         std::to_string(node->firmware_minor) + "." +
                         std::to_string(node->firmware_patch);
  }
  return m;
}

FrameStamp since_epoch(std::chrono::steady_clock::time_point epoch) {
  return [epoch](const transport::WireFrame& frame) {
    return headlink_frame_message(frame, epoch).header.stamp;
  };
}

transport::FrameTap headlink_frame_publisher(topics::Bus& bus,
                                             std::chrono::steady_clock::time_point epoch) {
  return headlink_frame_publisher(bus, since_epoch(epoch));
}

struct HeadStatusPublisher::State {
  State(topics::Bus& b, FrameStamp s) : bus{b}, stamp{std::move(s)} {}
  topics::Bus& bus;
  FrameStamp stamp;
  std::mutex mutex;  // the frames come from the transport's sending and receiving threads
  HeadStatusTracker tracker;
};

HeadStatusPublisher::HeadStatusPublisher(topics::Bus& bus, FrameStamp stamp)
    : state_{std::make_unique<State>(bus, std::move(stamp))} {}

HeadStatusPublisher::~HeadStatusPublisher() = default;

void HeadStatusPublisher::push(const transport::WireFrame& frame) {
  if (!state_->bus.wanted(topics::topic::kHeadStatus)) return;
  std::lock_guard lock{state_->mutex};
  if (auto s = state_->tracker.push(frame, state_->stamp(frame)))
    state_->bus.publish(topics::topic::kHeadStatus, std::move(*s));
}

void HeadStatusPublisher::tick(topics::Time now) {
  if (!state_->bus.wanted(topics::topic::kHeadStatus)) return;
  std::lock_guard lock{state_->mutex};
  if (auto s = state_->tracker.tick(now))
    state_->bus.publish(topics::topic::kHeadStatus, std::move(*s));
}

transport::FrameTap headlink_frame_publisher(topics::Bus& bus, FrameStamp stamp) {
  auto status = std::make_shared<HeadStatusPublisher>(bus, stamp);
  return headlink_frame_publisher(bus, std::move(stamp), std::move(status));
}

transport::FrameTap headlink_frame_publisher(topics::Bus& bus, FrameStamp stamp,
                                             std::shared_ptr<HeadStatusPublisher> status) {
  return [&bus, stamp = std::move(stamp), status](const transport::WireFrame& frame) {
    if (bus.wanted(topics::topic::kHeadlinkFrames)) {
      topics::HeadlinkFrame m = headlink_frame_message(frame, frame.host_time);
      m.header.stamp = stamp(frame);
      bus.publish(topics::topic::kHeadlinkFrames, std::move(m));
    }
    status->push(frame);
  };
}

HeadlinkFrameTap::HeadlinkFrameTap(transport::MessageChannel& channel, topics::Bus& bus,
                                   std::chrono::steady_clock::time_point epoch)
    : HeadlinkFrameTap(channel, bus, since_epoch(epoch)) {}

HeadlinkFrameTap::HeadlinkFrameTap(transport::MessageChannel& channel, topics::Bus& bus,
                                   FrameStamp stamp)
    : channel_{&channel} {
  if (!bus.wanted(topics::topic::kHeadlinkFrames) && !bus.wanted(topics::topic::kHeadStatus)) {
    channel_ = nullptr;
    return;
  }
  channel.set_frame_tap(headlink_frame_publisher(bus, std::move(stamp)));
}

HeadlinkFrameTap::~HeadlinkFrameTap() {
  stop();
}

void HeadlinkFrameTap::stop() {
  if (channel_ != nullptr) channel_->set_frame_tap({});
  channel_ = nullptr;
}

}  // namespace vergence::robot
