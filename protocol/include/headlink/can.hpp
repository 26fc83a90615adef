// headlink over CAN: 29-bit identifiers, single- and multi-frame transfers with a tail byte,
// CRC-16 over the reassembled payload, classic (MTU 8) and FD (MTU up to 64, valid DLC
// lengths), and a fixed-capacity reassembler driven by timestamps the caller passes in.
//
// Identifier (29 bits, lower value wins arbitration):
//   28..26 priority (0 = most urgent)   25..18 message id   17..11 destination node
//   10..4  source node                   3..0  FD padding bytes before the tail (last frame)
// Tail byte (last data byte of every frame):
//   bit 7 start of transfer, bit 6 end of transfer, bit 5 toggle (1 in the first frame,
//   alternating), bits 4..0 transfer id (per message id at the sender, +1 per transfer).
// A transfer whose payload fits one frame (MTU-1 bytes) is sent as one frame without CRC (the
// CAN CRC covers it); a longer one is payload + CRC-16/CCITT-FALSE (little-endian) cut into
// MTU-1 byte chunks, each followed by its tail byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/codec.hpp"
#include "headlink/crc.hpp"
#include "headlink/error.hpp"
#include "headlink/messages.hpp"

namespace headlink::can {

inline constexpr std::size_t kClassicMtu = 8;
inline constexpr std::size_t kFdMtu = 64;
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;

enum class Priority : std::uint8_t {
  exceptional = 0,  ///< quick stop
  immediate = 1,    ///< heartbeat, its absence stops the axes
  fast = 2,         ///< motion commands and their replies
  high = 3,         ///< capture events (time critical for vision)
  nominal = 4,      ///< periodic telemetry
  low = 5,          ///< parameters, status, time sync
  slow = 6,         ///< bootloader traffic
  optional = 7,
};

struct CanId {
  Priority priority = Priority::nominal;
  std::uint8_t message_id = 0;
  std::uint8_t source = kNodeAnonymous;
  std::uint8_t destination = kNodeBroadcast;
  bool operator==(const CanId&) const = default;
};

/// The priority each message is sent with.
[[nodiscard]] constexpr Priority default_priority(MessageId id) {
  switch (id) {
    case MessageId::quick_stop:
      return Priority::exceptional;
    case MessageId::heartbeat:
      return Priority::immediate;
    case MessageId::move_axis:
    case MessageId::saccade:
    case MessageId::saccade_planned:
    case MessageId::set_velocity:
    case MessageId::enable_axes:
    case MessageId::home_axes:
    case MessageId::ack:
      return Priority::fast;
    case MessageId::capture_event:
    case MessageId::fault_report:
      return Priority::high;
    case MessageId::axis_states:
    case MessageId::axis_state:
    case MessageId::odometry:
      return Priority::nominal;
    case MessageId::boot_enter:
    case MessageId::boot_erase:
    case MessageId::boot_write:
    case MessageId::boot_verify:
    case MessageId::boot_jump:
    case MessageId::boot_ack:
      return Priority::slow;
    default:
      return Priority::low;
  }
}

[[nodiscard]] constexpr std::uint32_t pack_id(const CanId& id, std::uint8_t padding = 0) {
  return (static_cast<std::uint32_t>(id.priority) & 0x7U) << 26 |
         static_cast<std::uint32_t>(id.message_id) << 18 |
         (static_cast<std::uint32_t>(id.destination) & 0x7FU) << 11 |
         (static_cast<std::uint32_t>(id.source) & 0x7FU) << 4 |
         (static_cast<std::uint32_t>(padding) & 0xFU);
}

struct UnpackedId {
  CanId id;
  std::uint8_t padding = 0;
};

/// bad_framing for identifiers wider than 29 bits or with the broadcast id as source.
[[nodiscard]] constexpr Result<UnpackedId> unpack_id(std::uint32_t raw) {
  if ((raw & ~kExtendedIdMask) != 0U) return {Error::bad_framing, {}};
  UnpackedId u;
  u.id.priority = static_cast<Priority>((raw >> 26) & 0x7U);
  u.id.message_id = static_cast<std::uint8_t>((raw >> 18) & 0xFFU);
  u.id.destination = static_cast<std::uint8_t>((raw >> 11) & 0x7FU);
  u.id.source = static_cast<std::uint8_t>((raw >> 4) & 0x7FU);
  u.padding = static_cast<std::uint8_t>(raw & 0xFU);
  if (u.id.source == kNodeBroadcast) return {Error::bad_framing, {}};
  return {Error::ok, u};
}

// ---- data lengths ------------------------------------------------------------------------

inline constexpr std::array<std::uint8_t, 16> kDlcToLength{0, 1,  2,  3,  4,  5,  6,  7,
                                                           8, 12, 16, 20, 24, 32, 48, 64};

[[nodiscard]] constexpr bool is_valid_length(std::size_t length, bool fd) {
  if (!fd) return length <= kClassicMtu;
  for (const std::uint8_t l : kDlcToLength) {
    if (l == length) return true;
  }
  return false;
}

/// Smallest valid FD data length >= length (64 for anything larger).
[[nodiscard]] constexpr std::size_t fd_round_up(std::size_t length) {
  for (const std::uint8_t l : kDlcToLength) {
    if (l >= length) return l;
  }
  return kFdMtu;
}

[[nodiscard]] constexpr std::uint8_t length_to_dlc(std::size_t length) {
  for (std::size_t dlc = 0; dlc < kDlcToLength.size(); ++dlc) {
    if (kDlcToLength[dlc] >= length) return static_cast<std::uint8_t>(dlc);
  }
  return 15;
}

struct Frame {
  std::uint32_t id = 0;   ///< 29-bit extended identifier
  std::uint8_t size = 0;  ///< data length in bytes (a valid length for classic or FD)
  bool fd = false;
  std::array<std::uint8_t, kFdMtu> data{};
  [[nodiscard]] std::span<const std::uint8_t> bytes() const { return {data.data(), size}; }
};

// ---- tail byte ---------------------------------------------------------------------------

inline constexpr std::uint8_t kTailStart = 0x80;
inline constexpr std::uint8_t kTailEnd = 0x40;
inline constexpr std::uint8_t kTailToggle = 0x20;
inline constexpr std::uint8_t kTransferIdMask = 0x1F;

[[nodiscard]] constexpr std::uint8_t make_tail(bool start, bool end, bool toggle,
                                               std::uint8_t transfer_id) {
  return static_cast<std::uint8_t>((start ? kTailStart : 0U) | (end ? kTailEnd : 0U) |
                                   (toggle ? kTailToggle : 0U) | (transfer_id & kTransferIdMask));
}

// ---- transmit ----------------------------------------------------------------------------

/// True for the MTUs headlink uses: 8 (classic) and any valid FD length from 8 to 64.
[[nodiscard]] constexpr bool is_valid_mtu(std::size_t mtu) {
  return mtu >= kClassicMtu && mtu <= kFdMtu && is_valid_length(mtu, true);
}

/// Number of frames a payload takes at this MTU.
[[nodiscard]] constexpr std::size_t frame_count(std::size_t payload_size, std::size_t mtu) {
  const std::size_t chunk = mtu - 1;
  if (payload_size <= chunk) return 1;
  return (payload_size + 2 + chunk - 1) / chunk;
}

/// Sizes (data lengths, padding and tail included) of each frame of a transfer; for the bus
/// load. Returns the frame count; sizes beyond out.size() are not written.
[[nodiscard]] constexpr std::size_t frame_sizes(std::size_t payload_size, std::size_t mtu,
                                                std::span<std::size_t> out) {
  const std::size_t n = frame_count(payload_size, mtu);
  const bool fd = mtu > kClassicMtu;
  const std::size_t total = n == 1 ? payload_size : payload_size + 2;
  for (std::size_t i = 0; i < n && i < out.size(); ++i) {
    const std::size_t content = i + 1 < n ? mtu - 1 : total - (mtu - 1) * (n - 1);
    out[i] = fd ? fd_round_up(content + 1) : content + 1;
  }
  return n;
}

/// Cuts one transfer into frames and calls emit(const Frame&) for each, in order. `fd`
/// frames are used when mtu > 8. Errors: too_long (payload > kMaxPayloadBytes),
/// out_of_range (invalid mtu or node id).
template <class Emit>
constexpr Error send_transfer(const CanId& id, std::uint8_t transfer_id,
                              std::span<const std::uint8_t> payload, std::size_t mtu, Emit&& emit) {
  if (!is_valid_mtu(mtu)) return Error::out_of_range;
  if (id.source > kMaxNodeId || id.source == kNodeBroadcast || id.destination > kMaxNodeId) {
    return Error::out_of_range;
  }
  if (payload.size() > kMaxPayloadBytes) return Error::too_long;
  const bool fd = mtu > kClassicMtu;
  const std::size_t chunk = mtu - 1;
  const bool single = payload.size() <= chunk;
  std::array<std::uint8_t, 2> crc_bytes{};
  if (!single) {
    const std::uint16_t crc = crc16(payload);
    crc_bytes = {static_cast<std::uint8_t>(crc & 0xFFU), static_cast<std::uint8_t>(crc >> 8)};
  }
  const std::size_t total = single ? payload.size() : payload.size() + 2;
  auto byte_at = [&](std::size_t i) {
    return i < payload.size() ? payload[i] : crc_bytes[i - payload.size()];
  };

  bool toggle = true;
  for (std::size_t offset = 0; offset < total || offset == 0; offset += chunk) {
    const std::size_t n = total - offset < chunk ? total - offset : chunk;
    const bool start = offset == 0;
    const bool end = offset + n >= total;
    Frame f;
    f.fd = fd;
    for (std::size_t i = 0; i < n; ++i)
      f.data[i] = byte_at(offset + i);
    std::size_t size = n + 1;
    std::uint8_t padding = 0;
    if (fd && !is_valid_length(size, true)) {
      const std::size_t padded = fd_round_up(size);
      padding = static_cast<std::uint8_t>(padded - size);
      for (std::size_t i = 0; i < padding; ++i)
        f.data[n + i] = 0;
      size = padded;
    }
    f.data[size - 1] = make_tail(start, end, toggle, transfer_id);
    f.size = static_cast<std::uint8_t>(size);
    f.id = pack_id(id, padding);
    emit(static_cast<const Frame&>(f));
    toggle = !toggle;
    if (end) break;
  }
  return Error::ok;
}

/// Transfer ids of one sender: one 5-bit counter per message id.
class TransferIds {
 public:
  constexpr std::uint8_t next(std::uint8_t message_id) {
    const std::uint8_t t = ids_[message_id];
    ids_[message_id] = static_cast<std::uint8_t>((t + 1U) & kTransferIdMask);
    return t;
  }

 private:
  std::array<std::uint8_t, 256> ids_{};
};

/// Encodes a message and sends it as one transfer with its default priority.
template <Message M, class Emit>
constexpr Error send_message(const M& m, std::uint8_t source, std::uint8_t destination,
                             TransferIds& ids, std::size_t mtu, Emit&& emit) {
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  if (!enc.ok()) return enc.error;
  const CanId id{default_priority(M::kInfo.id), static_cast<std::uint8_t>(M::kInfo.id), source,
                 destination};
  return send_transfer(id, ids.next(id.message_id),
                       std::span<const std::uint8_t>(buf.data(), enc.value), mtu,
                       static_cast<Emit&&>(emit));
}

// ---- receive -----------------------------------------------------------------------------

struct ReassemblerConfig {
  /// This node's id; frames for other destinations are counted as wrong_destination.
  std::uint8_t local_node = kHostNodeId;
  /// Accept frames for every destination (a bus monitor).
  bool promiscuous = false;
  /// A transfer whose frames stop for this long is abandoned; a repeated transfer id within
  /// this time is a duplicate.
  std::uint64_t transfer_timeout_us = kCanTransferTimeoutUs;
};

struct PushResult {
  Error error = Error::ok;  ///< ok when the frame was accepted
  bool complete = false;    ///< a transfer completed with this frame: see transfer
  std::uint8_t transfer_id = 0;
  Priority priority = Priority::nominal;
  Envelope transfer{};  ///< payload valid until the next push
};

/// Reassembles transfers from frames of any number of sources, interleaved, with `Sessions`
/// concurrent (source, message, destination) sessions of `Capacity` bytes each. No heap;
/// constant work per frame apart from a scan of the sessions.
template <std::size_t Sessions = 8, std::size_t Capacity = kMaxPayloadBytes + 2>
class Reassembler {
 public:
  constexpr explicit Reassembler(ReassemblerConfig config = {}) : config_(config) {}

  constexpr PushResult push(const Frame& frame, std::uint64_t now_us) {
    PushResult r = push_impl(frame, now_us);
    counters_.count(r.error);
    return r;
  }

  /// Abandons transfers whose frames stopped more than the timeout ago; returns how many.
  constexpr std::size_t expire(std::uint64_t now_us) {
    std::size_t n = 0;
    for (Session& s : sessions_) {
      if (s.used && s.in_progress && now_us - s.last_frame_us > config_.transfer_timeout_us) {
        s.in_progress = false;
        counters_.count(Error::timeout);
        ++n;
      }
    }
    return n;
  }

  [[nodiscard]] constexpr const ErrorCounters& counters() const { return counters_; }
  [[nodiscard]] constexpr const ReassemblerConfig& config() const { return config_; }

 private:
  struct Session {
    bool used = false;
    bool in_progress = false;
    CanId key{};
    std::uint8_t transfer_id = 0;
    bool expect_toggle = true;
    bool have_last = false;  // a completed transfer, for duplicate detection
    std::uint8_t last_transfer_id = 0;
    std::uint64_t last_complete_us = 0;
    std::uint64_t start_us = 0;
    std::uint64_t last_frame_us = 0;
    std::uint16_t last_chunk_crc = 0;  // CRC-16 of the previous frame's content
    std::uint8_t last_chunk_size = 0;
    std::size_t size = 0;
    std::array<std::uint8_t, Capacity> buffer{};
  };

  static constexpr bool same_key(const CanId& a, const CanId& b) {
    return a.message_id == b.message_id && a.source == b.source && a.destination == b.destination;
  }

  constexpr Session* find(const CanId& key) {
    for (Session& s : sessions_) {
      if (s.used && same_key(s.key, key)) return &s;
    }
    return nullptr;
  }

  constexpr Session* allocate(const CanId& key, std::uint64_t now_us) {
    Session* victim = nullptr;
    for (Session& s : sessions_) {
      if (!s.used) {
        victim = &s;
        break;
      }
      const bool stale = !s.in_progress || now_us - s.last_frame_us > config_.transfer_timeout_us;
      if (stale && (victim == nullptr || s.last_frame_us < victim->last_frame_us)) victim = &s;
    }
    if (victim == nullptr) return nullptr;
    if (victim->used && victim->in_progress) counters_.count(Error::timeout);
    *victim = Session{};
    victim->used = true;
    victim->key = key;
    return victim;
  }

  constexpr PushResult complete(Session& s, std::size_t payload_size, Priority priority) {
    s.in_progress = false;
    s.have_last = true;
    s.last_transfer_id = s.transfer_id;
    s.last_complete_us = s.last_frame_us;
    PushResult r;
    r.complete = true;
    r.transfer_id = s.transfer_id;
    r.priority = priority;
    r.transfer.message_id = s.key.message_id;
    r.transfer.source = s.key.source;
    r.transfer.destination = s.key.destination;
    r.transfer.timestamp_us = s.start_us;
    r.transfer.payload = std::span<const std::uint8_t>(s.buffer.data(), payload_size);
    return r;
  }

  constexpr PushResult push_impl(const Frame& frame, std::uint64_t now_us) {
    if (frame.size == 0 || !is_valid_length(frame.size, frame.fd)) return {Error::bad_framing};
    const auto id = unpack_id(frame.id);
    if (!id.ok()) return {Error::bad_framing};
    const CanId key = id.value.id;
    const std::uint8_t padding = id.value.padding;
    if (padding != 0 && (!frame.fd || padding >= frame.size)) return {Error::bad_framing};
    if (!config_.promiscuous && key.destination != kNodeBroadcast &&
        key.destination != config_.local_node) {
      return {Error::wrong_destination};
    }
    const std::uint8_t tail = frame.data[frame.size - 1U];
    const bool start = (tail & kTailStart) != 0U;
    const bool end = (tail & kTailEnd) != 0U;
    const bool toggle = (tail & kTailToggle) != 0U;
    const auto tid = static_cast<std::uint8_t>(tail & kTransferIdMask);
    if (padding != 0 && !end) return {Error::bad_framing};
    const std::size_t content = frame.size - 1U - padding;
    const std::span<const std::uint8_t> chunk(frame.data.data(), content);

    Session* s = find(key);
    if (s != nullptr && s->in_progress && now_us - s->last_frame_us > config_.transfer_timeout_us) {
      s->in_progress = false;
      counters_.count(Error::timeout);
    }
    const bool recent =
        s != nullptr && s->have_last && now_us - s->last_complete_us <= config_.transfer_timeout_us;

    if (start) {
      if (!toggle) return {Error::bad_framing};
      if (s != nullptr && s->in_progress) {
        if (s->transfer_id == tid) return {Error::duplicate};  // its first frame again
        counters_.count(Error::incomplete);                    // a new one replaces it
        s->in_progress = false;
      }
      if (recent && s->last_transfer_id == tid) return {Error::duplicate};
      if (s == nullptr) s = allocate(key, now_us);
      if (s == nullptr) return {Error::no_capacity};
      if (content > Capacity) return {Error::too_long};
      for (std::size_t i = 0; i < content; ++i)
        s->buffer[i] = chunk[i];
      s->size = content;
      s->transfer_id = tid;
      s->start_us = now_us;
      s->last_frame_us = now_us;
      if (end) return complete(*s, content, key.priority);
      s->in_progress = true;
      s->expect_toggle = false;
      s->last_chunk_crc = crc16(chunk);
      s->last_chunk_size = static_cast<std::uint8_t>(content);
      return {Error::ok};
    }

    if (s == nullptr || !s->in_progress) {
      if (recent && s->last_transfer_id == tid) return {Error::duplicate};  // after completion
      return {Error::out_of_order};  // its start frame was lost or comes later
    }
    if (s->transfer_id != tid) return {Error::out_of_order};
    if (toggle != s->expect_toggle) {
      if (content == s->last_chunk_size && crc16(chunk) == s->last_chunk_crc) {
        return {Error::duplicate};
      }
      s->in_progress = false;  // a frame is missing or frames were swapped
      return {Error::out_of_order};
    }
    if (s->size + content > Capacity) {
      s->in_progress = false;
      return {Error::too_long};
    }
    for (std::size_t i = 0; i < content; ++i)
      s->buffer[s->size + i] = chunk[i];
    s->size += content;
    s->last_frame_us = now_us;
    s->expect_toggle = !s->expect_toggle;
    s->last_chunk_crc = crc16(chunk);
    s->last_chunk_size = static_cast<std::uint8_t>(content);
    if (!end) return {Error::ok};
    if (s->size < 3) {
      s->in_progress = false;
      return {Error::truncated};
    }
    const std::size_t payload_size = s->size - 2;
    const auto expected =
        static_cast<std::uint16_t>(s->buffer[payload_size] | (s->buffer[payload_size + 1] << 8));
    if (crc16(std::span<const std::uint8_t>(s->buffer.data(), payload_size)) != expected) {
      s->in_progress = false;
      return {Error::bad_crc};
    }
    return complete(*s, payload_size, key.priority);
  }

  ReassemblerConfig config_;
  ErrorCounters counters_{};
  std::array<Session, Sessions> sessions_{};
};

}  // namespace headlink::can
