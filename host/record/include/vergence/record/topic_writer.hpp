// Recording the typed stream (host/topics) the way rosbag2 does: one schema per message type,
// named by its ROS 2 type ("sensor_msgs/msg/Image") with the ros2msg text of its definition,
// one channel per topic with message encoding "cdr", and every message as its CDR bytes — so
// ROS 2, Foxglove and any MCAP reader decode our files with the schema the file carries.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "vergence/record/error.hpp"
#include "vergence/record/writer.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/cdr.hpp"
#include "vergence/topics/schema.hpp"

namespace vergence::record {

// A ROS time in nanoseconds; a negative one (never published by this project) as 0.
inline std::uint64_t time_ns(const topics::Time& t) {
  if (t.sec < 0) return 0;
  return static_cast<std::uint64_t>(t.sec) * 1'000'000'000u + t.nanosec;
}

class TopicWriter {
 public:
  explicit TopicWriter(Writer& writer) : writer_(writer) {}

  // The channel of a topic, registered (with T's schema, once per type) on first use. A topic
  // carries one type: asking for another is a RecordError.
  template <topics::RosMessage T>
  std::uint16_t channel(std::string_view topic, const Metadata& metadata = {}) {
    const auto found = channels_.find(topic);
    if (found != channels_.end()) {
      if (found->second.type != T::kRosType)
        throw RecordError{writer_.path().string() + ": topic '" + std::string{topic} +
                          "' carries " + found->second.type + ", not " + std::string{T::kRosType}};
      return found->second.id;
    }
    const auto given = channel_metadata_.find(topic);
    const std::uint16_t id = writer_.add_channel(
        schema<T>(), topic, "cdr",
        metadata.empty() && given != channel_metadata_.end() ? given->second : metadata);
    channels_.emplace(std::string{topic}, Entry{id, std::string{T::kRosType}, 0});
    return id;
  }

  // The metadata of a topic's channel (a map of strings the MCAP Channel record carries), for
  // when its channel is registered by the first message. RecordError if it already was.
  void set_channel_metadata(std::string_view topic, Metadata metadata) {
    if (channels_.find(topic) != channels_.end())
      throw RecordError{writer_.path().string() + ": the channel of '" + std::string{topic} +
                        "' is already written; give its metadata before its first message"};
    channel_metadata_[std::string{topic}] = std::move(metadata);
  }

  // One message, CDR-encoded; the sequence counts per topic from 0. The publish time defaults
  // to the log time.
  template <topics::RosMessage T>
  void write(std::string_view topic, const T& message, std::uint64_t log_time_ns,
             std::optional<std::uint64_t> publish_time_ns = std::nullopt) {
    const std::uint16_t id = channel<T>(topic);
    const auto bytes = topics::cdr_encode(message);
    Entry& entry = channels_.find(topic)->second;
    writer_.write(id, entry.sequence++, log_time_ns, publish_time_ns.value_or(log_time_ns), bytes);
  }

  // A message of the stream: logged at `log_time_ns` (when the recorder got it), published at
  // its stamp.
  void write(const topics::Message& message, std::uint64_t log_time_ns) {
    if (!message.payload) return;
    std::visit(
        [&](const auto& payload) {
          write(message.topic, payload, log_time_ns, time_ns(message.stamp));
        },
        *message.payload);
  }

 private:
  struct Entry {
    std::uint16_t id = 0;
    std::string type;
    std::uint32_t sequence = 0;
  };

  template <topics::RosMessage T>
  std::uint16_t schema() {
    const std::string name{T::kRosType};
    if (const auto found = schemas_.find(name); found != schemas_.end()) return found->second;
    const std::string text = topics::ros2msg_schema<T>();
    const std::uint16_t id = writer_.add_schema(
        name, "ros2msg", {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
    schemas_.emplace(name, id);
    return id;
  }

  Writer& writer_;
  std::map<std::string, std::uint16_t> schemas_;
  std::map<std::string, Entry, std::less<>> channels_;
  std::map<std::string, Metadata, std::less<>> channel_metadata_;
};

}  // namespace vergence::record
