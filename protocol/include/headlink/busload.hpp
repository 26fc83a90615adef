// Worst-case CAN bus load of a telemetry configuration, on classic CAN and on CAN FD, for
// headlink's 29-bit identifiers. Worst case = every stuffable bit stuffed at the maximum rate
// (one stuff bit per four bits after the first), as in Davis, Burns, Bril & Lukkien, "Controller
// Area Network (CAN) schedulability analysis: refuted, revisited and revised" (2007), eq. (5),
// and for FD the frame format of ISO 11898-1:2015 (fixed stuff bits in the CRC field).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"

namespace headlink::busload {

/// Bits on the wire of one classic extended frame with n data bytes, worst-case stuffing,
/// including the 3-bit interframe space: 54 + 8n stuffable bits (SOF, 29-bit id, SRR, IDE,
/// RTR, r1, r0, DLC, data, CRC) and 13 that are not (CRC delimiter, ACK, EOF, IFS).
[[nodiscard]] constexpr std::size_t classic_frame_bits(std::size_t n) {
  const std::size_t stuffable = 54 + 8 * n;
  return stuffable + 13 + (stuffable - 1) / 4;
}

struct FdFrameBits {
  std::size_t nominal;  ///< bits at the nominal (arbitration) rate
  std::size_t data;     ///< bits at the data rate
};

/// One CAN FD extended frame with bit-rate switch and n data bytes (a valid FD length),
/// worst-case stuffing. Nominal phase: SOF, 29-bit id, SRR, IDE, RRS, FDF, res, BRS (36 bits,
/// dynamically stuffed) and ACK slot, ACK delimiter, EOF, IFS (12). Data phase: ESI, DLC and
/// data (dynamically stuffed), stuff count (4) and CRC (17 bits up to 16 bytes, else 21) with
/// one fixed stuff bit per 4 bits plus one, and the CRC delimiter.
[[nodiscard]] constexpr FdFrameBits fd_frame_bits(std::size_t n) {
  const std::size_t arbitration = 36;
  const std::size_t nominal = arbitration + (arbitration - 1) / 4 + 12;
  const std::size_t dynamic = 5 + 8 * n;
  const std::size_t crc = n <= 16 ? 17 : 21;
  const std::size_t crc_field = 4 + crc;
  const std::size_t data = dynamic + (dynamic - 1) / 4 + crc_field + (crc_field / 4 + 1) + 1;
  return {nominal, data};
}

struct Stream {
  MessageId id;
  double rate_hz;
};

struct Bus {
  double nominal_bit_s = 1e6;
  double data_bit_s = 5e6;  ///< FD data phase; ignored for classic
};

struct StreamLoad {
  MessageId id{};
  double rate_hz = 0;
  std::size_t payload_bytes = 0;
  std::size_t classic_frames = 0;
  double classic_s_per_s = 0;  ///< fraction of a classic 1 Mbit/s bus
  std::size_t fd_frames = 0;
  double fd_s_per_s = 0;  ///< fraction of an FD 1/5 Mbit/s bus
};

/// Largest payload of a message id in this catalogue (0 for unknown ids).
[[nodiscard]] constexpr std::size_t payload_bytes(MessageId id) {
  std::size_t size = 0;
  [&]<class... Ms>(MessageList<Ms...> /*list*/) {
    ((Ms::kInfo.id == id ? (size = max_payload_size<Ms>(), 0) : 0), ...);
  }(Catalogue{});
  return size;
}

/// Seconds of bus time per transfer of this payload at this MTU.
[[nodiscard]] constexpr double transfer_time_s(std::size_t payload, std::size_t mtu,
                                               const Bus& bus) {
  std::array<std::size_t, 32> sizes{};
  const std::size_t n = can::frame_sizes(payload, mtu, sizes);
  double t = 0;
  for (std::size_t i = 0; i < n && i < sizes.size(); ++i) {
    if (mtu == can::kClassicMtu) {
      t += static_cast<double>(classic_frame_bits(sizes[i])) / bus.nominal_bit_s;
    } else {
      const FdFrameBits b = fd_frame_bits(sizes[i]);
      t += static_cast<double>(b.nominal) / bus.nominal_bit_s +
           static_cast<double>(b.data) / bus.data_bit_s;
    }
  }
  return t;
}

[[nodiscard]] constexpr StreamLoad stream_load(const Stream& s, const Bus& classic = {},
                                               const Bus& fd = {}) {
  StreamLoad l;
  l.id = s.id;
  l.rate_hz = s.rate_hz;
  l.payload_bytes = payload_bytes(s.id);
  l.classic_frames = can::frame_count(l.payload_bytes, can::kClassicMtu);
  l.classic_s_per_s = s.rate_hz * transfer_time_s(l.payload_bytes, can::kClassicMtu, classic);
  l.fd_frames = can::frame_count(l.payload_bytes, can::kFdMtu);
  l.fd_s_per_s = s.rate_hz * transfer_time_s(l.payload_bytes, can::kFdMtu, fd);
  return l;
}

/// The default telemetry set: every axis (AxisStates) and odometry at 200 Hz, the host's
/// heartbeat and the node's status at their default periods.
inline constexpr std::array<Stream, 4> kDefaultStreams{
    Stream{MessageId::axis_states, kDefaultTelemetryRateHz},
    Stream{MessageId::odometry, kDefaultTelemetryRateHz},
    Stream{MessageId::heartbeat, 1e6 / kHeartbeatPeriodUs},
    Stream{MessageId::node_status, 1e6 / kNodeStatusPeriodUs},
};

/// The design limit for the default set on classic CAN at 1 Mbit/s.
inline constexpr double kClassicLoadLimit = 0.40;

struct Total {
  double classic = 0;
  double fd = 0;
};

[[nodiscard]] constexpr Total total_load(std::span<const Stream> streams) {
  Total t;
  for (const Stream& s : streams) {
    const StreamLoad l = stream_load(s);
    t.classic += l.classic_s_per_s;
    t.fd += l.fd_s_per_s;
  }
  return t;
}

}  // namespace headlink::busload
