// The recorder: a sink of the typed stream (host/topics) that writes every message it is given
// into an MCAP file as rosbag2 would (TopicWriter), logged at its stamp — the robot's time, so a
// simulated run's file plays back on the simulation's clock. Attach it queued: a disk that
// stalls costs the robot nothing, and what the queue had to drop is in the bus's stats.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

#include "vergence/record/topic_writer.hpp"
#include "vergence/record/writer.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::record {

class Recorder final : public topics::Sink {
 public:
  // Creates the file now (RecordError naming it when it cannot be), so that an output that
  // cannot be written fails before a run starts, not after it.
  explicit Recorder(const std::filesystem::path& path, WriterOptions options = {});

  std::string name() const override;
  void receive(const topics::Message& message) override;
  // Writes the last chunk, the indexes and the footer. RecordError naming the file on failure.
  void close() override;

  // The metadata of a topic's channel (what the headlink frames were written with), given
  // before the topic's first message. RecordError if its channel is already written.
  void set_channel_metadata(std::string_view topic, Metadata metadata);

  // A Metadata record (what the run was asked to do, for a replay).
  void add_metadata(const std::string& name, const Metadata& metadata);

  const std::filesystem::path& path() const { return writer_.path(); }
  std::uint64_t messages() const;
  // The file was closed without an error: it has its summary and footer.
  bool complete() const;

 private:
  mutable std::mutex mutex_;
  bool complete_ = false;
  Writer writer_;
  TopicWriter topics_;
};

}  // namespace vergence::record
