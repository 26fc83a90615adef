// The headlink frames of a link as messages of the typed stream: every frame the host sends to
// the head controller or receives from it, on /headlink/frames (topics::HeadlinkFrame), stamped
// with the host's steady clock since the run (or the recording) started — the clock the rest of
// a robot's stream is stamped with. What `vergence head monitor --record` and `vergence run` on
// a robot record, and what `vergence head decode FILE.mcap` decodes again (docs/recording.md).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "headlink/messages.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/vergence_messages.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::robot {

// A frame as a message, stamped `frame.host_time - epoch`.
topics::HeadlinkFrame headlink_frame_message(const transport::WireFrame& frame,
                                             std::chrono::steady_clock::time_point epoch);
// A recorded frame as the decoder takes it: host_time is its stamp (since the epoch), bytes
// point into `message.data`.
transport::WireFrame wire_frame_of(const topics::HeadlinkFrame& message);

// The /headlink/frames channel's metadata: the catalogue the host encodes and decodes with
// (schema_hash "0x%08x", protocol_version "major.minor"), the transport's kind and name, the
// clock of the stamps, and, when it is known, the node's own view (its Hello: node_schema_hash,
// node_protocol_version, node_firmware).
std::map<std::string, std::string> headlink_channel_metadata(
    transport::MessageChannel& channel, const std::optional<headlink::Hello>& node = std::nullopt);

// The stamp a frame is published with: on a robot its host time since the run's epoch; in a
// simulation the simulated clock (the frame's host time is the wall's, which the simulation's
// stream does not use).
using FrameStamp = std::function<topics::Time(const transport::WireFrame&)>;
FrameStamp since_epoch(std::chrono::steady_clock::time_point epoch);

// The head's status (/head/status) of the frames of one link, published on `bus`: the frames
// come from the link's tap, and tick() — from a loop of the caller's — lets a silence be told
// when no frame at all flows. Thread-safe.
class HeadStatusPublisher {
 public:
  HeadStatusPublisher(topics::Bus& bus, FrameStamp stamp);
  ~HeadStatusPublisher();
  HeadStatusPublisher(const HeadStatusPublisher&) = delete;
  HeadStatusPublisher& operator=(const HeadStatusPublisher&) = delete;
  void push(const transport::WireFrame& frame);
  void tick(topics::Time now);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A frame tap that publishes every frame on `bus` (topic /headlink/frames), stamped since
// `epoch` (or by `stamp`), and the head's status made from them (/head/status,
// HeadStatusTracker), each when a sink wants it; for a channel destroyed before the bus is.
transport::FrameTap headlink_frame_publisher(topics::Bus& bus,
                                             std::chrono::steady_clock::time_point epoch);
transport::FrameTap headlink_frame_publisher(topics::Bus& bus, FrameStamp stamp);
// ... with the head's status published by `status` (for its tick()s).
transport::FrameTap headlink_frame_publisher(topics::Bus& bus, FrameStamp stamp,
                                             std::shared_ptr<HeadStatusPublisher> status);

// While it lives, every frame of `channel` is published on `bus` (topic /headlink/frames),
// stamped since `epoch`, and the head's status (/head/status); the tap is removed when it is
// destroyed or stop()ped, which must happen before the bus is closed or destroyed. Costs nothing
// when no sink wants either topic.
class HeadlinkFrameTap {
 public:
  HeadlinkFrameTap(transport::MessageChannel& channel, topics::Bus& bus,
                   std::chrono::steady_clock::time_point epoch);
  HeadlinkFrameTap(transport::MessageChannel& channel, topics::Bus& bus, FrameStamp stamp);
  ~HeadlinkFrameTap();
  HeadlinkFrameTap(const HeadlinkFrameTap&) = delete;
  HeadlinkFrameTap& operator=(const HeadlinkFrameTap&) = delete;
  void stop();

 private:
  transport::MessageChannel* channel_;
};

}  // namespace vergence::robot
