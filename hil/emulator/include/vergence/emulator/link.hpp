// The in-process headlink link between a host (a test, or a bridge to a real transport) and the
// emulated node, with the link faults of faults.hpp applied in simulated time.
//
// Units are whole messages (message id + payload + source node), i.e. what a framing layer
// delivers after its checks. The node end is the firmware core's fw::Transport; the host end is
// host_send()/host_receive(). Nothing is lost silently: every frame that is not delivered is
// counted under the reason (LinkStats), and the node's send() returns false when its transmit
// queue is full or the bus is off, as the board's would.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "vergence/fw/hal.hpp"
#include "vergence/plant/random.hpp"

namespace vergence::emulator {

struct LinkMessage {
  std::uint8_t message_id = 0;
  std::vector<std::uint8_t> payload;
  std::uint8_t source_node = 0;
  std::uint64_t sent_us = 0;  // simulated time it was sent
};

// The conditions of one direction at a moment (the sum of the active faults).
struct LinkConditions {
  double loss_probability = 0.0;
  double corruption_probability = 0.0;
  std::uint32_t corruption_bits = 1;
  double delay_s = 0.0;
  double jitter_s = 0.0;
  double duplication_probability = 0.0;
  double reorder_probability = 0.0;
  bool bus_off = false;
  bool silenced = false;
};

struct LinkStats {
  std::uint64_t sent = 0;        // frames offered to the link
  std::uint64_t delivered = 0;   // frames taken by the receiver
  std::uint64_t lost = 0;        // dropped by frame_loss
  std::uint64_t corrupt = 0;     // rejected by the receiver's CRC (corruption fault)
  std::uint64_t duplicated = 0;  // extra copies made
  std::uint64_t reordered = 0;   // frames held back behind the next one
  std::uint64_t bus_off = 0;     // dropped while the bus was off
  std::uint64_t silenced = 0;    // dropped by host_silence
  std::uint64_t queue_full = 0;  // refused because the transmit queue was full
};

// One direction: a queue of frames with their delivery times.
class LinkChannel {
 public:
  // A frame held back for reordering is released after this long if no other frame overtakes it.
  static constexpr std::uint64_t kMaxHoldUs = 5000;

  LinkChannel(std::size_t capacity, std::uint64_t seed) : capacity_(capacity), rng_(seed) {}

  // Offers a frame at time now_us under the given conditions. False only when the queue is full
  // or the bus is off (the sender learns of it); frames lost on the wire return true.
  bool send(LinkMessage message, std::uint64_t now_us, const LinkConditions& conditions);
  // The next frame due at now_us, in delivery order.
  std::optional<LinkMessage> receive(std::uint64_t now_us);
  // Everything in flight is lost (a reset of the node, a bus going down).
  void clear() {
    queue_.clear();
    held_.reset();
  }
  std::size_t in_flight() const { return queue_.size() + (held_ ? 1U : 0U); }

  const LinkStats& stats() const { return stats_; }

 private:
  struct Entry {
    std::uint64_t deliver_us;
    std::uint64_t order;
    LinkMessage message;
  };
  void enqueue(LinkMessage message, std::uint64_t deliver_us);

  std::size_t capacity_;
  plant::Rng rng_;
  std::deque<Entry> queue_;          // sorted by (deliver_us, order)
  std::optional<LinkMessage> held_;  // a frame held back for reordering
  std::uint64_t held_deliver_us_ = 0;
  std::uint64_t order_ = 0;
  LinkStats stats_;
};

class InProcessLink final : public fw::Transport {
 public:
  InProcessLink(std::size_t capacity, std::uint64_t seed, std::uint8_t host_node = 1);

  // The emulator moves time and sets the conditions.
  void set_time_us(std::uint64_t now_us) { now_us_ = now_us; }
  void set_conditions(const LinkConditions& host_to_node, const LinkConditions& node_to_host) {
    to_node_conditions_ = host_to_node;
    to_host_conditions_ = node_to_host;
  }
  // A reset of the node: frames in flight either way are lost.
  void reset() {
    to_node_.clear();
    to_host_.clear();
  }

  // --- node side (fw::Transport) ---
  bool receive(fw::ReceivedMessage& out) override;
  bool send(std::uint16_t message_id, std::span<const std::uint8_t> payload) override;

  // --- host side ---
  bool host_send(std::uint8_t message_id, std::span<const std::uint8_t> payload);
  std::optional<LinkMessage> host_receive();

  const LinkStats& host_to_node_stats() const { return to_node_.stats(); }
  const LinkStats& node_to_host_stats() const { return to_host_.stats(); }

 private:
  std::uint64_t now_us_ = 0;
  std::uint8_t host_node_;
  LinkChannel to_node_;
  LinkChannel to_host_;
  LinkConditions to_node_conditions_;
  LinkConditions to_host_conditions_;
  LinkMessage current_;  // the node's last received message (its payload span points here)
};

}  // namespace vergence::emulator
