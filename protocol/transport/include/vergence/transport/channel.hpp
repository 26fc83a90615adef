// Message channels: headlink messages (id, addressing, payload) over a transport, with the
// framing the transport needs — CAN transfers (headlink/can.hpp) on a FrameTransport, COBS +
// CRC-32 frames (headlink/stream.hpp) on a StreamTransport. The client, `vergence head` and the
// emulator's host side all speak through this one interface.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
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

// One frame as it crossed the wire, handed to a channel's frame tap: a CAN frame (its identifier
// and data) or, on a byte stream, one COBS frame with its delimiter — the bytes exactly as they
// were sent or read, also when they do not decode.
struct WireFrame {
  enum class Direction : std::uint8_t { sent, received };
  // The link it crossed: CAN classic or FD frames, or headlink stream framing over a serial
  // line (a pty too) or USB bulk endpoints.
  enum class Kind : std::uint8_t { can_classic, can_fd, serial, usb };
  Direction direction = Direction::sent;
  Kind kind = Kind::can_classic;
  std::uint32_t can_id = 0;  // CAN only
  bool can_extended = false;
  std::span<const std::uint8_t> bytes;  // valid during the call only
  SteadyClock::time_point host_time{};  // sent, or read from the transport
};
const char* to_string(WireFrame::Kind kind);

// Called for every frame a channel sends or receives, on the thread that sent or received it.
using FrameTap = std::function<void(const WireFrame&)>;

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

  // Every frame sent or received from now on is handed to `tap` (an empty one removes it). When
  // set_frame_tap returns, the previous tap is no longer running and will not be called again.
  // Without a tap a frame costs one atomic load. The tap must not call back into the channel.
  void set_frame_tap(FrameTap tap);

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
  bool tapped() const { return tapped_.load(std::memory_order_acquire); }
  // Hands a frame to the tap, if one is (still) set.
  void tap(const WireFrame& frame);

 private:
  std::uint8_t local_node_;
  std::atomic<bool> tapped_{false};
  std::mutex tap_mutex_;
  FrameTap tap_;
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
