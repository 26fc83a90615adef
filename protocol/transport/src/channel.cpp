#include "vergence/transport/channel.hpp"

#include <algorithm>

#include "headlink/can.hpp"
#include "headlink/stream.hpp"

namespace vergence::transport {

std::uint64_t steady_us(SteadyClock::time_point t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count());
}

const char* to_string(WireFrame::Kind kind) {
  switch (kind) {
    case WireFrame::Kind::can_classic:
      return "can";
    case WireFrame::Kind::can_fd:
      return "can_fd";
    case WireFrame::Kind::serial:
      return "serial";
    case WireFrame::Kind::usb:
      return "usb";
  }
  return "?";
}

void MessageChannel::set_frame_tap(FrameTap tap) {
  std::lock_guard lock{tap_mutex_};
  tap_ = std::move(tap);
  tapped_.store(static_cast<bool>(tap_), std::memory_order_release);
}

void MessageChannel::tap(const WireFrame& frame) {
  std::lock_guard lock{tap_mutex_};
  if (tap_) tap_(frame);
}

namespace {

WireFrame can_wire_frame(WireFrame::Direction direction, const CanFrame& frame) {
  WireFrame w;
  w.direction = direction;
  w.kind = frame.fd ? WireFrame::Kind::can_fd : WireFrame::Kind::can_classic;
  w.can_id = frame.id;
  w.can_extended = frame.extended;
  w.bytes = frame.payload();
  w.host_time = SteadyClock::now();
  return w;
}

class CanChannel final : public MessageChannel {
 public:
  CanChannel(FrameTransport& transport, ChannelOptions options)
      : MessageChannel{options.local_node},
        transport_{transport},
        reassembler_{headlink::can::ReassemblerConfig{options.local_node, options.promiscuous,
                                                      headlink::kCanTransferTimeoutUs}} {}

  IoStatus send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
                std::uint8_t destination, Duration timeout) override {
    const Deadline deadline{timeout};
    const std::size_t mtu = transport_.max_payload() >= headlink::can::kFdMtu
                                ? headlink::can::kFdMtu
                                : headlink::can::kClassicMtu;
    const auto priority =
        headlink::can::default_priority(static_cast<headlink::MessageId>(message_id));
    const headlink::can::CanId id{priority, message_id, local_node(), destination};
    IoStatus status = IoStatus::ok;
    std::lock_guard lock{send_mutex_};
    const auto error = headlink::can::send_transfer(
        id, transfer_ids_.next(message_id), payload, mtu, [&](const headlink::can::Frame& f) {
          if (status != IoStatus::ok) return;
          CanFrame frame;
          frame.id = f.id;
          frame.extended = true;
          frame.fd = f.fd;
          frame.bitrate_switch = f.fd;
          frame.size = f.size;
          std::copy_n(f.data.begin(), f.size, frame.data.begin());
          status = transport_.send(frame, std::max(deadline.remaining(), Duration::zero()));
          if (status == IoStatus::ok && tapped())
            tap(can_wire_frame(WireFrame::Direction::sent, frame));
        });
    if (error != headlink::Error::ok) return IoStatus::error;
    return status;
  }

  IoStatus receive(ReceivedMessage& message, Duration timeout) override {
    const Deadline deadline{timeout};
    std::lock_guard lock{receive_mutex_};
    for (;;) {
      CanFrame frame;
      const IoStatus status =
          transport_.receive(frame, std::max(deadline.remaining(), Duration::zero()));
      if (status != IoStatus::ok) return status;
      if (tapped()) tap(can_wire_frame(WireFrame::Direction::received, frame));
      if (!frame.extended) continue;  // headlink uses 29-bit identifiers only
      headlink::can::Frame f;
      f.id = frame.id;
      f.size = frame.size;
      f.fd = frame.fd;
      std::copy_n(frame.data.begin(), frame.size, f.data.begin());
      const auto now = SteadyClock::now();
      const auto result = reassembler_.push(f, steady_us(now));
      if (!result.complete) continue;
      message.message_id = result.transfer.message_id;
      message.source = result.transfer.source;
      message.destination = result.transfer.destination;
      message.payload.assign(result.transfer.payload.begin(), result.transfer.payload.end());
      message.host_time =
          SteadyClock::time_point{std::chrono::microseconds{result.transfer.timestamp_us}};
      return IoStatus::ok;
    }
  }

  FramingCounters framing_counters() const override {
    std::lock_guard lock{receive_mutex_};
    return reassembler_.counters();
  }
  Transport& transport() override { return transport_; }

 private:
  FrameTransport& transport_;
  std::mutex send_mutex_;
  headlink::can::TransferIds transfer_ids_;
  mutable std::mutex receive_mutex_;
  headlink::can::Reassembler<16> reassembler_;
};

class StreamChannel final : public MessageChannel {
 public:
  StreamChannel(StreamTransport& transport, ChannelOptions options)
      : MessageChannel{options.local_node},
        transport_{transport},
        options_{options},
        kind_{transport.name().rfind("usb:", 0) == 0 ? WireFrame::Kind::usb
                                                     : WireFrame::Kind::serial} {}

  IoStatus send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
                std::uint8_t destination, Duration timeout) override {
    std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> out{};
    const auto encoded =
        headlink::stream::encode_frame(message_id, local_node(), destination, payload, out);
    if (!encoded.ok()) return IoStatus::error;
    std::lock_guard lock{send_mutex_};
    const IoResult r = transport_.write({out.data(), encoded.value}, timeout);
    if (r.bytes != 0 && tapped()) {
      WireFrame w;
      w.direction = WireFrame::Direction::sent;
      w.kind = kind_;
      w.bytes = {out.data(), r.bytes};
      w.host_time = SteadyClock::now();
      tap(w);
    }
    return r.status;
  }

  IoStatus receive(ReceivedMessage& message, Duration timeout) override {
    const Deadline deadline{timeout};
    std::lock_guard lock{receive_mutex_};
    for (;;) {
      while (pos_ < size_) {
        const std::uint8_t byte = buffer_[pos_++];
        const auto result = deframer_.push(byte, steady_us(received_at_));
        if (!result.complete) continue;
        const auto& f = result.frame;
        if (!options_.promiscuous && f.destination != headlink::kNodeBroadcast &&
            f.destination != local_node())
          continue;
        message.message_id = f.message_id;
        message.source = f.source;
        message.destination = f.destination;
        message.payload.assign(f.payload.begin(), f.payload.end());
        message.host_time = SteadyClock::time_point{std::chrono::microseconds{f.timestamp_us}};
        return IoStatus::ok;
      }
      const auto r = transport_.read(buffer_, std::max(deadline.remaining(), Duration::zero()));
      if (r.status != IoStatus::ok) return r.status;
      received_at_ = SteadyClock::now();
      pos_ = 0;
      size_ = r.bytes;
      if (tapped())
        tap_received({buffer_.data(), size_});
      else
        rx_frame_.clear();  // a frame cut by a tap that went away is not handed to the next
    }
  }

  FramingCounters framing_counters() const override {
    std::lock_guard lock{receive_mutex_};
    return deframer_.counters();
  }
  Transport& transport() override { return transport_; }

 private:
  // The bytes just read, cut into frames at their delimiters for the tap: each frame as it was
  // read, stamped with the read that brought its first byte. A lone delimiter (a sender's idle
  // or resynchronising zero) is no frame; a run of bytes longer than any frame without a
  // delimiter is handed on as it is (the decoder counts it as a framing error), so that this
  // buffer stays bounded.
  void tap_received(std::span<const std::uint8_t> bytes) {
    for (const std::uint8_t b : bytes) {
      if (rx_frame_.empty()) rx_frame_at_ = received_at_;
      rx_frame_.push_back(b);
      const bool end = b == headlink::stream::kDelimiter;
      if (end && rx_frame_.size() == 1) {
        rx_frame_.clear();
        continue;
      }
      if (!end && rx_frame_.size() < headlink::stream::kMaxEncodedBytes) continue;
      WireFrame w;
      w.direction = WireFrame::Direction::received;
      w.kind = kind_;
      w.bytes = rx_frame_;
      w.host_time = rx_frame_at_;
      tap(w);
      rx_frame_.clear();
    }
  }

  StreamTransport& transport_;
  ChannelOptions options_;
  WireFrame::Kind kind_;
  std::vector<std::uint8_t> rx_frame_;  // the frame being read, while tapped
  SteadyClock::time_point rx_frame_at_{};
  std::mutex send_mutex_;
  mutable std::mutex receive_mutex_;
  headlink::stream::Deframer deframer_;
  std::array<std::uint8_t, 4096> buffer_{};
  std::size_t pos_ = 0;
  std::size_t size_ = 0;
  SteadyClock::time_point received_at_{};
};

}  // namespace

std::unique_ptr<MessageChannel> make_can_channel(FrameTransport& transport,
                                                 ChannelOptions options) {
  return std::make_unique<CanChannel>(transport, options);
}

std::unique_ptr<MessageChannel> make_stream_channel(StreamTransport& transport,
                                                    ChannelOptions options) {
  return std::make_unique<StreamChannel>(transport, options);
}

}  // namespace vergence::transport
