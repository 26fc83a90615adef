// Message channels: headlink messages (id, addressing, payload) over a transport, with the
// framing the transport needs — CAN transfers (headlink/can.hpp) on a FrameTransport, COBS +
// CRC-32 frames (headlink/stream.hpp) on a StreamTransport. The client, `vergence head` and the
// emulator's host side all speak through this one interface.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "headlink/error.hpp"
#include "headlink/messages.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

// One received message, owning its payload.
struct ReceivedMessage {
  std::uint8_t message_id = 0;
  std::uint8_t source = 0;
  std::uint8_t destination = 0;
  std::vector<std::uint8_t> payload;
  SteadyClock::time_point host_time{};  // when its first byte or frame arrived here
};

// Framing errors seen on receive, by kind (headlink::Error), for `monitor` and diagnostics.
using FramingCounters = headlink::ErrorCounters;

class MessageChannel {
 public:
  virtual ~MessageChannel() = default;
  // Sends one message. A CAN transfer of several frames is sent frame by frame; if a frame
  // cannot go within the timeout the status says so.
  virtual IoStatus send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
                        std::uint8_t destination, Duration timeout) = 0;
  // Waits up to `timeout` for one complete, checked message addressed to us (or broadcast).
  virtual IoStatus receive(ReceivedMessage& message, Duration timeout) = 0;
  virtual FramingCounters framing_counters() const = 0;
  virtual Transport& transport() = 0;
  std::uint8_t local_node() const { return local_node_; }

  template <headlink::Message M>
  IoStatus send_message(const M& m, std::uint8_t destination, Duration timeout) {
    std::array<std::uint8_t, headlink::kMaxPayloadBytes> buffer{};
    const auto encoded = headlink::encode(m, buffer);
    if (!encoded.ok()) return IoStatus::error;
    return send(static_cast<std::uint8_t>(M::kInfo.id), {buffer.data(), encoded.value}, destination,
                timeout);
  }

 protected:
  explicit MessageChannel(std::uint8_t local_node) : local_node_{local_node} {}

 private:
  std::uint8_t local_node_;
};

struct ChannelOptions {
  std::uint8_t local_node = headlink::kHostNodeId;
  // Receive messages for every destination (a bus monitor such as `vergence head monitor`).
  bool promiscuous = false;
};

// headlink CAN transfers on a frame transport; FD frames when the transport carries them.
std::unique_ptr<MessageChannel> make_can_channel(FrameTransport& transport,
                                                 ChannelOptions options = {});
// headlink stream frames on a byte transport.
std::unique_ptr<MessageChannel> make_stream_channel(StreamTransport& transport,
                                                    ChannelOptions options = {});

// Microseconds of the steady clock, the time base the reassembler's timeouts use.
std::uint64_t steady_us(SteadyClock::time_point t = SteadyClock::now());

}  // namespace vergence::transport
