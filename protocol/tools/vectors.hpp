// Golden vectors: deterministic instances of every message and their bytes in both framings.
// Shared by headlink-vectors (which writes tests/protocol/vectors/ when asked to), the vector
// test (which compares), the spec generator (worked examples) and the fuzz seed corpora.
// Host only (std::string).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace headlink::vectors {

/// Fills fields so that the encoded bytes count up 01 02 03 ... (each integer's bytes, little
/// endian, continue the count), which makes an endianness or order error visible by eye.
/// Enums and bools take the count modulo their range, byte strings a length of 5.
struct PatternFiller {
  std::uint8_t next = 1;

  template <class T>
  void fill(T& f) {
    if constexpr (std::is_same_v<T, bool>) {
      f = (next++ & 1U) != 0U;
    } else if constexpr (std::is_same_v<T, MessageId>) {
      f = static_cast<MessageId>(next++);
    } else if constexpr (WireEnum<T>) {
      using U = std::underlying_type_t<T>;
      U u = 0;
      for (std::size_t i = 0; i < sizeof(U); ++i) {
        u = static_cast<U>(u | static_cast<U>(static_cast<U>(next++) << (8U * i)));
      }
      f = static_cast<T>(static_cast<std::size_t>(u) % EnumTraits<T>::kNames.size());
    } else if constexpr (std::is_integral_v<T>) {
      using U = std::make_unsigned_t<T>;
      U u = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i) {
        u = static_cast<U>(u | static_cast<U>(static_cast<U>(next++) << (8U * i)));
      }
      f = static_cast<T>(u);
    } else {
      fill_compound(f);
    }
  }
  template <class T, std::size_t N>
  void fill_compound(std::array<T, N>& a) {
    for (T& x : a)
      fill(x);
  }
  template <std::size_t N>
  void fill_compound(Bytes<N>& b) {
    b = {};
    b.size = 5;
    for (std::size_t i = 0; i < 5; ++i)
      b.data[i] = next++;
  }
  template <class T>
  void operator()(T& f, const FieldInfo& /*info*/) {
    fill(f);
  }
};

template <Message M>
M pattern_message() {
  M m{};
  PatternFiller p;
  M::fields(m, p);
  return m;
}

/// "snake_case" of a message name ("AxisStates" -> "axis_states").
inline std::string snake_name(std::string_view camel) {
  std::string out;
  for (std::size_t i = 0; i < camel.size(); ++i) {
    const char c = camel[i];
    if (c >= 'A' && c <= 'Z') {
      if (i != 0) out += '_';
      out += static_cast<char>(c - 'A' + 'a');
    } else {
      out += c;
    }
  }
  return out;
}

inline std::string hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i != 0) s += ' ';
    s += kDigits[bytes[i] >> 4];
    s += kDigits[bytes[i] & 0xFU];
  }
  return s;
}

inline std::string hex32(std::uint32_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 7; i >= 0; --i)
    s += kDigits[(v >> (4 * i)) & 0xFU];
  return s;
}

template <Message M>
std::vector<std::uint8_t> payload_of(const M& m) {
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(enc.value)};
}

/// The addressing every vector uses: node 10 to the host (node 1), or the host to node 10.
template <Message M>
can::CanId vector_can_id() {
  const bool from_node = M::kInfo.direction == Direction::node_to_host;
  return can::CanId{can::default_priority(M::kInfo.id), static_cast<std::uint8_t>(M::kInfo.id),
                    from_node ? kDefaultHeadNodeId : kHostNodeId,
                    from_node ? kHostNodeId : kDefaultHeadNodeId};
}

/// Frames of one message at an MTU, transfer id 5.
template <Message M>
std::vector<can::Frame> can_frames(const M& m, std::size_t mtu) {
  const auto payload = payload_of(m);
  std::vector<can::Frame> frames;
  (void)can::send_transfer(vector_can_id<M>(), 5, payload, mtu,
                           [&](const can::Frame& f) { frames.push_back(f); });
  return frames;
}

template <Message M>
std::vector<std::uint8_t> stream_bytes(const M& m) {
  const can::CanId id = vector_can_id<M>();
  std::array<std::uint8_t, stream::kMaxEncodedBytes> out{};
  const auto r = stream::encode_message(m, id.source, id.destination, out);
  return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(r.value)};
}

/// The text of one vector: payload, classic CAN frames, CAN FD frames, stream bytes.
template <Message M>
std::string vector_text(const M& m, std::string_view label) {
  std::string s;
  s += "# " + std::string(M::kInfo.name) + " (" +
       hex(std::array<std::uint8_t, 1>{static_cast<std::uint8_t>(M::kInfo.id)}) + "), " +
       std::string(label) + "\n";
  s += "payload: " + hex(payload_of(m)) + "\n";
  for (const std::size_t mtu : {can::kClassicMtu, can::kFdMtu}) {
    for (const can::Frame& f : can_frames(m, mtu)) {
      s += (mtu == can::kClassicMtu ? "can8: " : "can64: ") + hex32(f.id) + " " + hex(f.bytes()) +
           "\n";
    }
  }
  s += "stream: " + hex(stream_bytes(m)) + "\n";
  return s;
}

// Realistic instances, used as worked examples in the spec and as vectors too.
inline MoveAxis example_move_axis() {
  MoveAxis m;
  m.tag = 42;
  m.axis = AxisId::pan;
  m.target = 523599;           // 30° in µrad
  m.max_velocity = 3'000'000;  // 3 rad/s
  m.max_acceleration = 20'000'000;
  return m;
}

inline AxisStates example_axis_states() {
  AxisStates m;
  m.timestamp_us = 1'234'567;
  m.seq = 812;
  m.position = {523599, -87266, 61086, 61086, 0, 1'250'000};
  m.velocity = {150, -20, 0, 0, 0, 500};
  m.effort_pct = {12, -3, 1, 1, 0, 20};
  m.status = {pack_axis_status(AxisMode::moving, 0),  pack_axis_status(AxisMode::holding, 0),
              pack_axis_status(AxisMode::holding, 0), pack_axis_status(AxisMode::holding, 0),
              pack_axis_status(AxisMode::holding, 0), pack_axis_status(AxisMode::velocity, 0)};
  return m;
}

inline Heartbeat example_heartbeat() {
  Heartbeat m;
  m.seq = 1000;
  return m;
}

/// Every vector file: name -> content.
inline std::map<std::string, std::string> all_vectors() {
  std::map<std::string, std::string> files;
  [&]<class... Ms>(MessageList<Ms...> /*list*/) {
    (
        [&] {
          const std::string id =
              hex(std::array<std::uint8_t, 1>{static_cast<std::uint8_t>(Ms::kInfo.id)});
          files[id + "_" + snake_name(Ms::kInfo.name) + ".txt"] =
              vector_text(Ms{}, "default values") + "\n" +
              vector_text(pattern_message<Ms>(), "pattern 01 02 03 ...");
        }(),
        ...);
  }(Catalogue{});
  files["examples.txt"] = vector_text(example_heartbeat(), "seq 1000") + "\n" +
                          vector_text(example_move_axis(), "pan to 30° at 3 rad/s") + "\n" +
                          vector_text(example_axis_states(), "head moving, robot driving");
  std::string hello = "# schema\n";
  hello += "protocol: " + std::to_string(kProtocolMajor) + "." + std::to_string(kProtocolMinor) +
           "\nschema_hash: " + hex32(kSchemaHash) + "\n";
  files["schema.txt"] = hello;
  return files;
}

}  // namespace headlink::vectors
