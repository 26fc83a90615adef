// The typed message stream: the pipelines publish timestamped messages on named topics into a
// Bus, and every output is a Sink attached to it (docs/topics.md).
//
// Two ways to attach a sink:
//  - inline: receive() runs on the publisher's thread, in publication order, before publish()
//    returns. For the cheap, deterministic collectors whose results the run's own outputs are
//    made of (the RunCollector behind metrics.json): nothing is ever dropped, and a run stays
//    bit-identical however the machine is loaded.
//  - queued: the sink has a thread of its own behind a bounded queue. publish() only appends;
//    when the queue is full the oldest message is dropped and counted, so a slow or stalled
//    sink (a disk, a network client) never slows the pipeline. close() delivers what is still
//    queued, then ends the thread.
// A sink whose receive() throws is detached from the stream (its error kept in stats()); the
// pipeline and the other sinks go on.
//
// publish() is safe to call from several threads; each publisher's messages reach each sink in
// the order that publisher sent them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "vergence/topics/ros_messages.hpp"
#include "vergence/topics/vergence_messages.hpp"

namespace vergence::topics {

// Every message type that is published on its own topic.
using Payload =
    std::variant<PoseWithCovarianceStamped, TFMessage, Odometry, OccupancyGrid, Image, CameraInfo,
                 JointState, LaserScan, NavSatFix, MarkerArray, Log, ActiveStep, FeatureMap,
                 RunInfo, RunSummary, PortCall, VehicleStep, MergeStep, VehicleSummary,
                 VehicleInput, PeerExchange, FeatureSearch, HeadlinkFrame, HeadStatus>;

struct Message {
  std::string topic;
  Time stamp;  // the time the content refers to (the header's stamp where it has one)
  std::shared_ptr<const Payload> payload;

  // The content as T, or nullptr if it is another type.
  template <class T>
  const T* get() const {
    return payload ? std::get_if<T>(payload.get()) : nullptr;
  }
  // The ROS 2 type name of the content ("sensor_msgs/msg/Image").
  std::string_view ros_type() const;
};

class Sink {
 public:
  virtual ~Sink() = default;
  // For stats and errors: "metrics", "mcap", "live", ...
  virtual std::string name() const = 0;
  // Whether the sink wants a topic's messages at all. Asked on every publish; a publisher may
  // ask Bus::wanted() first and skip building a message nobody wants (a copy of an image).
  virtual bool wants(std::string_view /*topic*/) const { return true; }
  virtual void receive(const Message& message) = 0;
  // The end of the stream: everything published has been received. Flush and finish here.
  virtual void close() {}
};

struct SinkStats {
  std::string name;
  bool queued = false;
  std::uint64_t received = 0;  // delivered to receive()
  std::uint64_t dropped = 0;   // queued sinks: the oldest given up when the queue was full
  std::size_t capacity = 0;    // queued sinks: the queue's bound
  std::string error;           // why the sink was detached (receive() or close() threw)
};

class Bus {
 public:
  Bus();
  ~Bus();  // close()s
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Attach before the first publish().
  void attach_inline(std::shared_ptr<Sink> sink);
  void attach_queued(std::shared_ptr<Sink> sink, std::size_t capacity = 1024);

  // Whether any attached sink wants the topic.
  bool wanted(std::string_view topic) const;

  template <class T>
  void publish(std::string_view topic, T message) {
    if (!wanted(topic)) return;
    const Time stamp = stamp_of(message);
    publish_payload(topic, stamp, std::make_shared<const Payload>(std::move(message)));
  }
  void publish_payload(std::string_view topic, Time stamp, std::shared_ptr<const Payload> payload);

  // Delivers what queued sinks still hold, calls every sink's close() and ends their threads.
  // Later publishes are ignored. Idempotent.
  void close();

  std::vector<SinkStats> stats() const;

 private:
  class Attached;
  class Queued;
  template <class T>
  static Time stamp_of(const T& m) {
    if constexpr (requires { m.header.stamp; })
      return m.header.stamp;
    else if constexpr (requires { m.stamp; })
      return m.stamp;
    else if constexpr (requires { m.transforms; })
      return m.transforms.empty() ? Time{} : m.transforms.front().header.stamp;
    else if constexpr (requires { m.markers; })
      return m.markers.empty() ? Time{} : m.markers.front().header.stamp;
    else
      return Time{};
  }

  mutable std::mutex mutex_;  // guards attaching, closing and inline delivery
  std::vector<std::unique_ptr<Attached>> sinks_;
  bool closed_ = false;
};

}  // namespace vergence::topics
