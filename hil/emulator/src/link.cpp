#include "vergence/emulator/link.hpp"

#include <algorithm>
#include <cmath>

namespace vergence::emulator {

void LinkChannel::enqueue(LinkMessage message, std::uint64_t deliver_us) {
  Entry entry{deliver_us, order_++, std::move(message)};
  // Keep the queue sorted; frames are nearly always appended at the back.
  auto it = queue_.end();
  while (it != queue_.begin()) {
    auto prev = std::prev(it);
    if (prev->deliver_us <= entry.deliver_us) break;
    it = prev;
  }
  queue_.insert(it, std::move(entry));
}

bool LinkChannel::send(LinkMessage message, std::uint64_t now_us, const LinkConditions& c) {
  ++stats_.sent;
  if (c.bus_off) {
    ++stats_.bus_off;
    return false;
  }
  if (in_flight() >= capacity_) {
    ++stats_.queue_full;
    return false;
  }
  if (c.silenced) {
    ++stats_.silenced;
    return true;
  }
  if (rng_.bernoulli(c.loss_probability)) {
    ++stats_.lost;
    return true;
  }
  if (rng_.bernoulli(c.corruption_probability)) {
    // Bit flips in a frame protected by a CRC-32: any 1-3 bit error is detected, so the
    // receiver discards the frame and counts it.
    ++stats_.corrupt;
    return true;
  }
  double delay_s = c.delay_s;
  if (c.jitter_s > 0.0) delay_s += c.jitter_s * rng_.uniform();
  const std::uint64_t deliver_us = now_us + static_cast<std::uint64_t>(std::llround(delay_s * 1e6));
  const bool duplicate = rng_.bernoulli(c.duplication_probability);
  if (held_) {
    // The held frame goes right after this one.
    enqueue(message, deliver_us);
    enqueue(std::move(*held_), std::max(deliver_us, held_deliver_us_));
    held_.reset();
  } else if (rng_.bernoulli(c.reorder_probability)) {
    ++stats_.reordered;
    held_ = message;
    held_deliver_us_ = deliver_us;
  } else {
    enqueue(message, deliver_us);
  }
  if (duplicate) {
    ++stats_.duplicated;
    enqueue(std::move(message), deliver_us);
  }
  return true;
}

std::optional<LinkMessage> LinkChannel::receive(std::uint64_t now_us) {
  if (held_ && now_us >= held_deliver_us_ + kMaxHoldUs) {
    // No frame came to overtake the held one: it goes on its way rather than being lost.
    enqueue(std::move(*held_), now_us);
    held_.reset();
  }
  if (queue_.empty() || queue_.front().deliver_us > now_us) return std::nullopt;
  LinkMessage m = std::move(queue_.front().message);
  queue_.pop_front();
  ++stats_.delivered;
  return m;
}

InProcessLink::InProcessLink(std::size_t capacity, std::uint64_t seed, std::uint8_t host_node)
    : host_node_(host_node),
      to_node_(capacity, plant::Rng::derive_seed(seed, 0)),
      to_host_(capacity, plant::Rng::derive_seed(seed, 1)) {}

bool InProcessLink::receive(fw::ReceivedMessage& out) {
  auto m = to_node_.receive(now_us_);
  if (!m) return false;
  current_ = std::move(*m);
  out.message_id = current_.message_id;
  out.payload = current_.payload;
  out.source_node = current_.source_node;
  out.received_us = now_us_;
  return true;
}

bool InProcessLink::send(std::uint16_t message_id, std::span<const std::uint8_t> payload) {
  if (message_id > 0xFFU) return false;
  LinkMessage m{
      static_cast<std::uint8_t>(message_id), {payload.begin(), payload.end()}, 0, now_us_};
  return to_host_.send(std::move(m), now_us_, to_host_conditions_);
}

bool InProcessLink::host_send(std::uint8_t message_id, std::span<const std::uint8_t> payload) {
  LinkMessage m{message_id, {payload.begin(), payload.end()}, host_node_, now_us_};
  return to_node_.send(std::move(m), now_us_, to_node_conditions_);
}

std::optional<LinkMessage> InProcessLink::host_receive() {
  return to_host_.receive(now_us_);
}

}  // namespace vergence::emulator
