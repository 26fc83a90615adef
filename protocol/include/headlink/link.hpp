// Framing-agnostic seams for the two ends of a link. The firmware core's dispatcher (and the
// host client) speak in (message id, payload, source/destination, time); a board or emulator
// puts CAN or stream framing around it with the adapters here:
//   receive: can::Reassembler / stream::Deframer  -> Envelope   -> headlink::dispatch(...)
//   send:    headlink::send(sink, message, dst)   -> MessageSink -> CanTransmitter (frames)
//                                                               -> StreamTransmitter (bytes)
// No heap: the interfaces have protected non-virtual destructors (never deleted through).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/can.hpp"
#include "headlink/codec.hpp"
#include "headlink/error.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace headlink {

/// Where encoded messages go. Implemented by the framings below, by tests, by in-process
/// links.
class MessageSink {
 public:
  virtual Error send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
                     std::uint8_t destination) = 0;

 protected:
  MessageSink() = default;
  MessageSink(const MessageSink&) = default;
  MessageSink& operator=(const MessageSink&) = default;
  ~MessageSink() = default;
};

/// Encodes a message and hands it to the sink.
template <Message M>
Error send(MessageSink& sink, const M& m, std::uint8_t destination) {
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  if (!enc.ok()) return enc.error;
  return sink.send(static_cast<std::uint8_t>(M::kInfo.id),
                   std::span<const std::uint8_t>(buf.data(), enc.value), destination);
}

namespace can {

/// Where CAN frames go (a bxCAN mailbox queue, SocketCAN, a simulated bus).
class FrameSink {
 public:
  /// Returns false if the frame could not be queued (the transfer is then reported as
  /// no_capacity).
  virtual bool send_frame(const Frame& frame) = 0;

 protected:
  FrameSink() = default;
  FrameSink(const FrameSink&) = default;
  FrameSink& operator=(const FrameSink&) = default;
  ~FrameSink() = default;
};

/// MessageSink over CAN: default priority per message, transfer ids per message id.
class Transmitter final : public MessageSink {
 public:
  constexpr Transmitter(FrameSink& frames, std::uint8_t source, std::size_t mtu = kClassicMtu)
      : frames_(frames), source_(source), mtu_(mtu) {}

  Error send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
             std::uint8_t destination) override {
    const CanId id{default_priority(static_cast<MessageId>(message_id)), message_id, source_,
                   destination};
    bool queued = true;
    const Error e = send_transfer(id, ids_.next(message_id), payload, mtu_, [&](const Frame& f) {
      queued = frames_.send_frame(f) && queued;
    });
    if (e != Error::ok) return e;
    return queued ? Error::ok : Error::no_capacity;
  }

 private:
  FrameSink& frames_;
  std::uint8_t source_;
  std::size_t mtu_;
  TransferIds ids_{};
};

}  // namespace can

namespace stream {

/// Where stream bytes go (a UART DMA buffer, a USB endpoint, a pty).
class ByteSink {
 public:
  /// Returns false if the bytes could not all be queued.
  virtual bool write(std::span<const std::uint8_t> bytes) = 0;

 protected:
  ByteSink() = default;
  ByteSink(const ByteSink&) = default;
  ByteSink& operator=(const ByteSink&) = default;
  ~ByteSink() = default;
};

/// MessageSink over a byte stream: one COBS frame per message.
class Transmitter final : public MessageSink {
 public:
  constexpr Transmitter(ByteSink& bytes, std::uint8_t source) : bytes_(bytes), source_(source) {}

  Error send(std::uint8_t message_id, std::span<const std::uint8_t> payload,
             std::uint8_t destination) override {
    std::array<std::uint8_t, kMaxEncodedBytes> out{};
    const auto enc = encode_frame(message_id, source_, destination, payload, out);
    if (!enc.ok()) return enc.error;
    return bytes_.write(std::span<const std::uint8_t>(out.data(), enc.value)) ? Error::ok
                                                                              : Error::no_capacity;
  }

 private:
  ByteSink& bytes_;
  std::uint8_t source_;
};

}  // namespace stream

}  // namespace headlink
