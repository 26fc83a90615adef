// A scripted head controller for the client's tests: the node side of headlink over any
// MessageChannel, answering Hello, commands and time sync, and sending telemetry on request.
// It is a test double with a known clock (offset and drift set by the test), not the firmware;
// the firmware core behind the real protocol is exercised by the HIL tests.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include "headlink/messages.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::link::testing {

class FakeNode {
 public:
  struct Config {
    std::uint8_t node_id = headlink::kDefaultHeadNodeId;
    headlink::VersionInfo version = headlink::local_version();
    std::uint32_t boot_counter = 7;
    double clock_offset_us = 5'000'000;  // node clock = host steady clock * (1 + drift) + offset
    double clock_drift_ppm = 40;
    headlink::AckCode move_reply = headlink::AckCode::ok;
    bool answer_hello = true;
    // When nonzero, NodeStatus and AxisStates are sent at this period (as a node streams them).
    transport::Duration telemetry_period{0};
    // Answer every MoveAxis also with an AxisStates whose pan position is the new target (as
    // the next servo tick would report it): the command-to-telemetry round trip.
    bool telemetry_on_move = false;
  };

  FakeNode(transport::MessageChannel& channel, Config config) : channel_{channel}, config_{config} {
    params_[1] = {headlink::ParamType::float32, 0x3F800000U};  // 1.0f
    params_[2] = {headlink::ParamType::int32, 100};
    thread_ = std::thread{[this] { run(); }};
  }
  ~FakeNode() {
    stop_ = true;
    thread_.join();
  }

  double node_clock_us(transport::SteadyClock::time_point t = transport::SteadyClock::now()) const {
    const double host = static_cast<double>(transport::steady_us(t));
    return host * (1.0 + config_.clock_drift_ppm * 1e-6) + config_.clock_offset_us;
  }

  headlink::Hello hello() const {
    headlink::Hello h;
    h.protocol_major = config_.version.major;
    h.protocol_minor = config_.version.minor;
    h.schema_hash = config_.version.schema_hash;
    h.firmware_major = 1;
    h.firmware_minor = 2;
    h.firmware_patch = 3;
    h.board_id = 2;
    h.node_id = config_.node_id;
    h.boot_counter = boot_counter_.load();
    return h;
  }

  // Reboots: a new boot counter, announced with a Hello as a real node does at boot.
  void reboot() {
    boot_counter_.fetch_add(1);
    channel_.send_message(hello(), headlink::kHostNodeId, std::chrono::seconds{1});
  }

  void send_axis_states(std::uint16_t seq) {
    headlink::AxisStates s;
    s.timestamp_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(node_clock_us()));
    s.seq = seq;
    s.position[0] = seq * 10;
    for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i)
      s.status[i] = headlink::pack_axis_status(headlink::AxisMode::holding, 0);
    channel_.send_message(s, headlink::kHostNodeId, std::chrono::milliseconds{100});
  }

  std::uint32_t heartbeats() const { return heartbeats_.load(); }
  std::uint32_t hellos() const { return hellos_.load(); }
  std::uint32_t quick_stops() const { return quick_stops_.load(); }
  headlink::MoveAxis last_move() const {
    std::lock_guard lock{mutex_};
    return last_move_;
  }

 private:
  void reply(const auto& m) {
    channel_.send_message(m, headlink::kHostNodeId, std::chrono::seconds{1});
  }

  void run() {
    transport::ReceivedMessage m;
    auto next_telemetry = transport::SteadyClock::now();
    std::uint16_t seq = 0;
    while (!stop_) {
      if (config_.telemetry_period > transport::Duration::zero() &&
          transport::SteadyClock::now() >= next_telemetry) {
        next_telemetry += config_.telemetry_period;
        headlink::NodeStatus st;
        st.timestamp_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(node_clock_us()));
        st.seq = seq;
        st.mode = headlink::NodeMode::operational;
        st.supply_mv = 24'000;
        st.uptime_s = 12;
        reply(st);
        send_axis_states(seq++);
      }
      const auto wait =
          config_.telemetry_period > transport::Duration::zero()
              ? std::max(transport::Duration::zero(),
                         std::chrono::duration_cast<transport::Duration>(
                             next_telemetry - transport::SteadyClock::now()))
              : std::chrono::duration_cast<transport::Duration>(std::chrono::milliseconds{20});
      if (channel_.receive(m, std::min(wait, std::chrono::duration_cast<transport::Duration>(
                                                 std::chrono::milliseconds{20}))) !=
          transport::IoStatus::ok)
        continue;
      const auto rx_node = static_cast<std::uint64_t>(node_clock_us(m.host_time));
      headlink::dispatch(m.message_id, m.payload, [&](const auto& msg) { on(msg, rx_node); });
    }
  }

  void on(const headlink::Hello&, std::uint64_t) {
    hellos_.fetch_add(1);
    if (config_.answer_hello) reply(hello());
  }
  void on(const headlink::Heartbeat&, std::uint64_t) { heartbeats_.fetch_add(1); }
  void on(const headlink::TimeSyncRequest& r, std::uint64_t rx_node) {
    reply(headlink::TimeSyncResponse{r.host_send_us, rx_node,
                                     static_cast<std::uint64_t>(node_clock_us())});
  }
  void on(const headlink::MoveAxis& c, std::uint64_t) {
    {
      std::lock_guard lock{mutex_};
      last_move_ = c;
    }
    reply(headlink::Ack{c.tag, headlink::MessageId::move_axis, config_.move_reply, 0});
    if (config_.telemetry_on_move) {
      headlink::AxisStates s;
      s.seq = move_seq_++;
      s.position[0] = c.target;
      channel_.send_message(s, headlink::kHostNodeId, std::chrono::milliseconds{100});
    }
  }
  void on(const headlink::Saccade& c, std::uint64_t) {
    reply(headlink::SaccadePlanned{
        c.tag, headlink::AckCode::ok,
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(node_clock_us())), 123'456});
  }
  void on(const headlink::QuickStop& c, std::uint64_t) {
    quick_stops_.fetch_add(1);
    reply(headlink::Ack{c.tag, headlink::MessageId::quick_stop, headlink::AckCode::ok, 0});
  }
  template <class C>
  requires requires(C c) { c.tag; }
  void on(const C& c, std::uint64_t) {
    if constexpr (std::is_same_v<C, headlink::ParamGet> || std::is_same_v<C, headlink::ParamSet>) {
      std::lock_guard lock{mutex_};
      headlink::ParamValue v{c.tag, c.param_id};
      const auto it = params_.find(c.param_id);
      if (it == params_.end()) {
        v.error = headlink::ParamError::unknown_id;
      } else {
        if constexpr (std::is_same_v<C, headlink::ParamSet>) {
          if (c.type != it->second.first)
            v.error = headlink::ParamError::wrong_type;
          else
            it->second.second = c.raw;
        }
        v.type = it->second.first;
        v.raw = it->second.second;
      }
      reply(v);
    } else {
      reply(headlink::Ack{c.tag, C::kInfo.id, headlink::AckCode::ok, 0});
    }
  }
  void on(const auto&, std::uint64_t) {}

  transport::MessageChannel& channel_;
  Config config_;
  std::atomic<std::uint32_t> boot_counter_{config_.boot_counter};
  std::atomic<std::uint32_t> heartbeats_{0};
  std::atomic<std::uint32_t> hellos_{0};
  std::atomic<std::uint32_t> quick_stops_{0};
  mutable std::mutex mutex_;
  headlink::MoveAxis last_move_{};
  std::map<std::uint16_t, std::pair<headlink::ParamType, std::uint32_t>> params_;
  std::uint16_t move_seq_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace vergence::link::testing
