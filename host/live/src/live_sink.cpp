#include "vergence/live/live_sink.hpp"

#include <type_traits>
#include <variant>
#include <vector>

#include "vergence/topics/cdr.hpp"
#include "vergence/topics/schema.hpp"

namespace vergence::live {
namespace {

std::uint64_t stamp_ns(const topics::Time& t) {
  if (t.sec < 0) return 0;
  return static_cast<std::uint64_t>(t.sec) * 1'000'000'000U + t.nanosec;
}

constexpr std::uint64_t kTimeStepNs = 20'000'000;

}  // namespace

void LiveSink::receive(const topics::Message& message) {
  if (!message.payload) return;
  if (server_->options().announce_time) {
    const std::uint64_t now = stamp_ns(message.stamp);
    if (now >= last_time_ns_ + kTimeStepNs) {
      last_time_ns_ = now;
      server_->broadcast_time(now);
    }
  }
  std::visit(
      [&](const auto& payload) {
        using T = std::decay_t<decltype(payload)>;
        auto found = channels_.find(message.topic);
        if (found == channels_.end()) {
          const std::uint32_t id =
              server_->advertise(message.topic, T::kRosType, topics::ros2msg_schema<T>());
          found = channels_.emplace(message.topic, id).first;
        }
        // Every kind but the heavy and frequent ones is latched for clients that join late
        // (and so encoded whether or not anyone listens now); images and port calls are
        // encoded only for a subscriber.
        constexpr bool latch = !std::is_same_v<T, topics::Image> &&
                               !std::is_same_v<T, topics::PortCall> &&
                               !std::is_same_v<T, topics::HeadlinkFrame>;
        if (!latch && !server_->subscribed(found->second)) return;
        server_->publish(
            found->second, stamp_ns(message.stamp),
            std::make_shared<const std::vector<std::uint8_t>>(topics::cdr_encode(payload)), latch);
      },
      *message.payload);
}

}  // namespace vergence::live
