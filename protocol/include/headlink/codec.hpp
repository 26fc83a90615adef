// Generic message codec: any struct that declares kInfo and a fields() list is a headlink
// message; encode, decode, size bounds, the schema hash and the field description for the
// docs all come from that one declaration. The catalogue itself is in messages.hpp.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "headlink/error.hpp"
#include "headlink/wire.hpp"

namespace headlink {

enum class MessageId : std::uint8_t;

enum class Direction : std::uint8_t { host_to_node, node_to_host, both };

[[nodiscard]] constexpr std::string_view to_string(Direction d) {
  switch (d) {
    case Direction::host_to_node:
      return "host → node";
    case Direction::node_to_host:
      return "node → host";
    case Direction::both:
      return "both";
  }
  return "invalid";
}

struct MessageInfo {
  MessageId id;
  std::string_view name;
  Direction direction;
  std::string_view description;
};

/// The largest payload of any headlink message; longer payloads are refused as too_long.
inline constexpr std::size_t kMaxPayloadBytes = 160;

/// A message: a struct with `static constexpr MessageInfo kInfo` and
/// `template <class Self, class V> static constexpr void fields(Self& m, V& v)` that calls
/// `v(m.field, FieldInfo{...})` once per field, in wire order.
template <class M>
concept Message = requires {
  { M::kInfo } -> std::convertible_to<MessageInfo>;
};

/// Shape of one field as the docs and the schema hash see it.
struct FieldShape {
  std::string_view type;  ///< "u8", "i32", "bool", "bytes", or the enum's name
  std::size_t count;      ///< array length (1 for scalars), capacity for bytes
  std::size_t min_size;   ///< encoded bytes, smallest
  std::size_t max_size;   ///< encoded bytes, largest
  bool is_array;
  bool is_bytes;
  bool is_enum;
};

namespace detail {

template <class T>
struct ShapeOf {
  static constexpr FieldShape get() {
    return {WireType<T>::name(), 1, WireType<T>::kMinSize, WireType<T>::kMaxSize, false, false,
            WireEnum<T>};
  }
};
template <class T, std::size_t N>
struct ShapeOf<std::array<T, N>> {
  static constexpr FieldShape get() {
    return {WireType<T>::name(),
            N,
            WireType<std::array<T, N>>::kMinSize,
            WireType<std::array<T, N>>::kMaxSize,
            true,
            false,
            WireEnum<T>};
  }
};
template <std::size_t N>
struct ShapeOf<Bytes<N>> {
  static constexpr FieldShape get() {
    return {"bytes", N,    WireType<Bytes<N>>::kMinSize, WireType<Bytes<N>>::kMaxSize, false,
            true,    false};
  }
};

struct EncodeVisitor {
  Writer& w;
  template <WireField T>
  constexpr void operator()(const T& f, const FieldInfo& /*info*/) {
    WireType<T>::write(w, f);
  }
};

struct DecodeVisitor {
  Reader& r;
  Error error = Error::ok;
  bool ended = false;  // the payload ended at the boundary of an appended field
  template <WireField T>
  constexpr void operator()(T& f, const FieldInfo& info) {
    if (error != Error::ok || ended) return;  // missing appended fields keep their default
    if (r.remaining() == 0 && info.since_minor > 0) {
      ended = true;
      return;
    }
    error = WireType<T>::read(r, f);
  }
};

struct SizeVisitor {
  std::size_t min_v1_0 = 0;  // the fields of minor 0: what a reader requires
  std::size_t max_size = 0;
  std::size_t fields = 0;
  template <WireField T>
  constexpr void operator()(const T& /*f*/, const FieldInfo& info) {
    if (info.since_minor == 0) min_v1_0 += WireType<T>::kMinSize;
    max_size += WireType<T>::kMaxSize;
    ++fields;
  }
};

// 32-bit FNV-1a, used for the schema hash.
struct Fnv1a {
  std::uint32_t h = 2166136261U;
  constexpr void byte(std::uint8_t b) {
    h ^= b;
    h *= 16777619U;
  }
  constexpr void text(std::string_view s) {
    for (const char c : s)
      byte(static_cast<std::uint8_t>(c));
    byte(0);  // separator, so that ("ab","c") != ("a","bc")
  }
  constexpr void number(std::size_t v) {
    for (int i = 0; i < 4; ++i)
      byte(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU));
  }
};

struct HashVisitor {
  Fnv1a& hash;
  template <WireField T>
  constexpr void operator()(const T& /*f*/, const FieldInfo& info) {
    const FieldShape s = ShapeOf<T>::get();
    hash.text(info.name);
    hash.text(s.type);
    hash.number(s.count);
    hash.number(s.max_size);
    hash.text(info.unit);
    hash.number(info.since_minor);
    if constexpr (WireEnum<T>) {
      for (const auto n : EnumTraits<T>::kNames)
        hash.text(n);
    }
  }
};

template <class F>
struct DescribeVisitor {
  F& f;
  template <WireField T>
  constexpr void operator()(const T& /*field*/, const FieldInfo& info) {
    f(info, ShapeOf<T>::get());
  }
};

}  // namespace detail

/// Smallest payload a reader accepts (every field of minor 0 present).
template <Message M>
[[nodiscard]] constexpr std::size_t min_payload_size() {
  const M m{};
  detail::SizeVisitor v;
  M::fields(m, v);
  return v.min_v1_0;
}

/// Largest payload this version encodes.
template <Message M>
[[nodiscard]] constexpr std::size_t max_payload_size() {
  const M m{};
  detail::SizeVisitor v;
  M::fields(m, v);
  return v.max_size;
}

/// Encodes m into out; returns the number of bytes written, or too_long if out is too small.
template <Message M>
[[nodiscard]] constexpr Result<std::size_t> encode(const M& m, std::span<std::uint8_t> out) {
  Writer w(out);
  detail::EncodeVisitor v{w};
  M::fields(m, v);
  if (w.overflow()) return {Error::too_long, 0};
  return {Error::ok, w.size()};
}

/// Decodes a payload into out (left untouched on error). A longer payload (a newer minor
/// version) is accepted and its extra bytes ignored; a shorter one is accepted if it ends at
/// the boundary of an appended field (since_minor > 0), whose default is then kept.
template <Message M>
[[nodiscard]] constexpr Error decode(std::span<const std::uint8_t> in, M& out) {
  if (in.size() > kMaxPayloadBytes) return Error::too_long;
  M m{};
  Reader r(in);
  detail::DecodeVisitor v{r};
  M::fields(m, v);
  if (v.error != Error::ok) return v.error;
  out = m;
  return Error::ok;
}

/// Calls f(const FieldInfo&, const FieldShape&) for each field of M, in wire order.
template <Message M, class F>
constexpr void for_each_field(F&& f) {
  const M m{};
  detail::DescribeVisitor<F> v{f};
  M::fields(m, v);
}

/// Hash of one message's layout: id, name, direction, and per field its name, type, shape,
/// unit and the minor version that added it.
template <Message M>
constexpr void hash_message(detail::Fnv1a& h) {
  h.byte(static_cast<std::uint8_t>(M::kInfo.id));
  h.text(M::kInfo.name);
  h.byte(static_cast<std::uint8_t>(M::kInfo.direction));
  const M m{};
  detail::HashVisitor v{h};
  M::fields(m, v);
}

}  // namespace headlink
