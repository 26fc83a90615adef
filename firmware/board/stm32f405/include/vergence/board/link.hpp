// headlink on the board's three transports: stream framing (COBS + CRC-32) on USART1 and on the
// USB bulk pipe, CAN transfers on bxCAN. Shared by the application and the bootloader.
//
// Replies and telemetry go out on the transport that the host last spoke on; until the host has
// spoken, on every transport that is up (so the boot-time Hello reaches whoever listens).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"
#include "vergence/board/bxcan.hpp"
#include "vergence/board/usart.hpp"
#include "vergence/board/usb_device.hpp"

namespace vergence::board {

/// USART1, the host's stream link.
using HostUsart = Usart<reg::kUsart1, 512, 2048>;

enum class LinkPort : std::uint8_t { none, uart, usb, can };

struct LinkMessage {
  std::uint8_t message_id = 0;
  std::uint8_t source = 0;
  std::span<const std::uint8_t> payload{};  ///< valid until the next Link::receive()
  std::uint64_t received_us = 0;
  LinkPort port = LinkPort::none;
};

struct LinkCounters {
  std::uint32_t rx_messages = 0;
  std::uint32_t tx_messages = 0;
  std::uint32_t tx_dropped = 0;         ///< no room on the transport
  std::uint32_t wrong_destination = 0;  ///< stream frames for another node
};

class Link {
 public:
  using NowUs = std::uint64_t (*)();

  /// `usb` and `can` may be null (a transport that is absent or did not start).
  Link(std::uint8_t node_id, NowUs now_us, HostUsart& uart, UsbDevice* usb, BxCan* can)
      : node_id_(node_id), now_us_(now_us), uart_(uart), usb_(usb), can_(can) {
    headlink::can::ReassemblerConfig rc;
    rc.local_node = node_id;
    reassembler_ = headlink::can::Reassembler<4>(rc);
  }

  /// Takes the next complete message for this node (or broadcast), if any. Non-blocking.
  bool receive(LinkMessage& out);

  /// Sends one message to the host; false when the active transport had no room.
  bool send(std::uint8_t message_id, std::span<const std::uint8_t> payload);

  template <headlink::Message M>
  bool send_message(const M& m) {
    std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
    const auto enc = headlink::encode(m, buf);
    if (!enc.ok()) return false;
    return send(static_cast<std::uint8_t>(M::kInfo.id),
                std::span<const std::uint8_t>(buf.data(), enc.value));
  }

  /// Waits (bounded) until the UART has sent what is queued: before a reset.
  void flush();

  [[nodiscard]] LinkPort active_port() const { return active_; }
  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  [[nodiscard]] std::uint8_t node_id() const { return node_id_; }
  [[nodiscard]] const headlink::ErrorCounters& uart_errors() const {
    return uart_deframer_.counters();
  }

 private:
  bool receive_stream(headlink::stream::Deframer& deframer, LinkPort port, LinkMessage& out);
  bool receive_can(LinkMessage& out);
  bool send_stream(LinkPort port, std::uint8_t message_id, std::span<const std::uint8_t> payload);
  bool send_can(std::uint8_t message_id, std::span<const std::uint8_t> payload);
  bool addressed_to_us(std::uint8_t destination) const {
    return destination == node_id_ || destination == headlink::kNodeBroadcast;
  }

  std::uint8_t node_id_;
  NowUs now_us_;
  HostUsart& uart_;
  UsbDevice* usb_;
  BxCan* can_;
  LinkPort active_ = LinkPort::none;
  headlink::stream::Deframer uart_deframer_;
  headlink::stream::Deframer usb_deframer_;
  headlink::can::Reassembler<4> reassembler_;
  headlink::can::TransferIds transfer_ids_;
  std::array<std::uint8_t, headlink::kMaxPayloadBytes> payload_{};
  LinkCounters counters_;
};

}  // namespace vergence::board
