#include "vergence/board/link.hpp"

namespace vergence::board {

bool Link::receive(LinkMessage& out) {
  if (receive_stream(uart_deframer_, LinkPort::uart, out)) return true;
  if (usb_ != nullptr && receive_stream(usb_deframer_, LinkPort::usb, out)) return true;
  if (can_ != nullptr && receive_can(out)) return true;
  return false;
}

// Bytes are taken one at a time so that the loop stops right after a complete frame: the
// deframer's payload stays valid until the next push, and it is copied out before that.
bool Link::receive_stream(headlink::stream::Deframer& deframer, LinkPort port, LinkMessage& out) {
  std::uint8_t byte = 0;
  for (;;) {
    const std::size_t n = port == LinkPort::uart ? uart_.read(std::span<std::uint8_t>(&byte, 1))
                                                 : usb_->read(std::span<std::uint8_t>(&byte, 1));
    if (n == 0) return false;
    const std::uint64_t now = now_us_();
    const auto r = deframer.push(byte, now);
    if (!r.complete) continue;
    if (!addressed_to_us(r.frame.destination)) {
      ++counters_.wrong_destination;
      continue;
    }
    const std::size_t size = r.frame.payload.size();
    for (std::size_t i = 0; i < size && i < payload_.size(); ++i)
      payload_[i] = r.frame.payload[i];
    out.message_id = r.frame.message_id;
    out.source = r.frame.source;
    out.payload = std::span<const std::uint8_t>(payload_.data(), size);
    out.received_us = now;
    out.port = port;
    active_ = port;
    ++counters_.rx_messages;
    return true;
  }
}

bool Link::receive_can(LinkMessage& out) {
  const std::uint64_t now = now_us_();
  reassembler_.expire(now);
  can_->poll();
  CanFrame f;
  while (can_->receive(f)) {
    if (!f.extended) continue;
    headlink::can::Frame hf;
    hf.id = f.id;
    hf.size = f.dlc;
    hf.fd = false;
    for (std::size_t i = 0; i < f.dlc && i < 8; ++i)
      hf.data[i] = f.data[i];
    const auto r = reassembler_.push(hf, now);
    if (!r.complete) continue;
    const std::size_t size = r.transfer.payload.size();
    for (std::size_t i = 0; i < size && i < payload_.size(); ++i) {
      payload_[i] = r.transfer.payload[i];
    }
    out.message_id = r.transfer.message_id;
    out.source = r.transfer.source;
    out.payload = std::span<const std::uint8_t>(payload_.data(), size);
    out.received_us = now;
    out.port = LinkPort::can;
    active_ = LinkPort::can;
    ++counters_.rx_messages;
    return true;
  }
  return false;
}

void Link::flush() {
  // 2048 bytes at 1 Mbit/s take 20 ms; USB and CAN are given as long by the loop count.
  for (std::uint32_t i = 0; i < 4'000'000u && !uart_.tx_idle(); ++i) {
    asm volatile("nop");
  }
  for (std::uint32_t i = 0; i < 2'000'000u; ++i)
    asm volatile("nop");
}

bool Link::send(std::uint8_t message_id, std::span<const std::uint8_t> payload) {
  bool ok = false;
  switch (active_) {
    case LinkPort::uart:
      ok = send_stream(LinkPort::uart, message_id, payload);
      break;
    case LinkPort::usb:
      ok = send_stream(LinkPort::usb, message_id, payload);
      break;
    case LinkPort::can:
      ok = send_can(message_id, payload);
      break;
    case LinkPort::none: {
      ok = send_stream(LinkPort::uart, message_id, payload);
      if (usb_ != nullptr && usb_->configured()) {
        ok = send_stream(LinkPort::usb, message_id, payload) || ok;
      }
      if (can_ != nullptr && can_->status().running) ok = send_can(message_id, payload) || ok;
      break;
    }
  }
  if (ok) {
    ++counters_.tx_messages;
  } else {
    ++counters_.tx_dropped;
  }
  return ok;
}

bool Link::send_stream(LinkPort port, std::uint8_t message_id,
                       std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> frame{};
  const auto enc =
      headlink::stream::encode_frame(message_id, node_id_, headlink::kHostNodeId, payload, frame);
  if (!enc.ok()) return false;
  const auto bytes = std::span<const std::uint8_t>(frame.data(), enc.value);
  if (port == LinkPort::uart) {
    if (uart_.tx_free() < bytes.size()) return false;  // whole frames only
    return uart_.write(bytes) == bytes.size();
  }
  if (usb_ == nullptr || !usb_->configured() || usb_->tx_free() < bytes.size()) return false;
  return usb_->write(bytes) == bytes.size();
}

bool Link::send_can(std::uint8_t message_id, std::span<const std::uint8_t> payload) {
  if (can_ == nullptr) return false;
  // Whole transfers only: a transfer cut short by a full queue would be discarded by the host.
  if (can_->tx_free() < headlink::can::frame_count(payload.size(), headlink::can::kClassicMtu)) {
    return false;
  }
  const headlink::can::CanId id{
      headlink::can::default_priority(static_cast<headlink::MessageId>(message_id)), message_id,
      node_id_, headlink::kHostNodeId};
  bool all_queued = true;
  const auto err =
      headlink::can::send_transfer(id, transfer_ids_.next(message_id), payload,
                                   headlink::can::kClassicMtu, [&](const headlink::can::Frame& hf) {
                                     CanFrame f;
                                     f.id = hf.id;
                                     f.extended = true;
                                     f.dlc = hf.size;
                                     for (std::size_t i = 0; i < hf.size && i < 8; ++i)
                                       f.data[i] = hf.data[i];
                                     all_queued = can_->send(f) && all_queued;
                                   });
  return err == headlink::Error::ok && all_queued;
}

}  // namespace vergence::board
