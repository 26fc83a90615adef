// The live view as a sink of the typed stream (host/topics): every topic becomes a channel of
// the Foxglove server (its ROS 2 type and ros2msg schema, as in a recording), and a message is
// encoded to CDR only when some client subscribes to its topic. Attach it queued
// (Bus::attach_queued): the robot never waits for the network. On a server that announces time
// (a replay), the messages' stamps are its time: broadcast as they advance, at most every 20 ms
// of it.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "vergence/live/server.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::live {

class LiveSink final : public topics::Sink {
 public:
  explicit LiveSink(std::shared_ptr<Server> server) : server_(std::move(server)) {}
  std::string name() const override { return "live"; }
  void receive(const topics::Message& message) override;

 private:
  std::shared_ptr<Server> server_;
  std::map<std::string, std::uint32_t, std::less<>> channels_;  // topic → channel
  std::uint64_t last_time_ns_ = 0;  // the last time broadcast (announce_time servers)
};

}  // namespace vergence::live
