// Wire primitives of headlink: explicit little-endian field-by-field encoding (never a memcpy
// of a struct), the field descriptors that every message declares once, and the visitors that
// turn one declaration into encode, decode, sizes, the schema hash and the documentation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>

#include "headlink/error.hpp"

namespace headlink {

/// Describes one field of a message: the single source of truth for docs and schema hash.
struct FieldInfo {
  std::string_view name;
  std::string_view unit;         ///< wire unit ("µrad", "µs", "" for none)
  std::string_view description;  ///< one line for the spec
  std::uint8_t since_minor = 0;  ///< protocol minor version that appended the field
};

/// Variable-length byte string on the wire: u8 length, then that many bytes (at most N).
template <std::size_t N>
struct Bytes {
  static_assert(N <= 255, "Bytes<N> carries a u8 length");
  static constexpr std::size_t kCapacity = N;
  std::uint8_t size = 0;
  std::array<std::uint8_t, N> data{};

  [[nodiscard]] constexpr std::span<const std::uint8_t> view() const {
    return std::span<const std::uint8_t>(data.data(), size);
  }
  /// Copies min(N, src.size()) bytes; returns false if src did not fit.
  constexpr bool assign(std::span<const std::uint8_t> src) {
    const std::size_t n = src.size() < N ? src.size() : N;
    for (std::size_t i = 0; i < N; ++i)
      data[i] = i < n ? src[i] : std::uint8_t{0};
    size = static_cast<std::uint8_t>(n);
    return n == src.size();
  }
  friend constexpr bool operator==(const Bytes& a, const Bytes& b) {
    if (a.size != b.size) return false;
    for (std::size_t i = 0; i < a.size && i < N; ++i) {
      if (a.data[i] != b.data[i]) return false;
    }
    return true;
  }
};

/// Every enum carried on the wire specialises EnumTraits with its name and value names;
/// values 0..names.size()-1 are valid, anything else decodes as Error::out_of_range.
template <class E>
struct EnumTraits;

template <class T>
concept WireEnum = std::is_enum_v<T> && requires {
  EnumTraits<T>::kName;
  EnumTraits<T>::kNames;
};

template <WireEnum E>
[[nodiscard]] constexpr bool is_valid(E e) {
  return static_cast<std::size_t>(static_cast<std::underlying_type_t<E>>(e)) <
         EnumTraits<E>::kNames.size();
}

template <WireEnum E>
[[nodiscard]] constexpr std::string_view to_string(E e) {
  return is_valid(e) ? EnumTraits<E>::kNames[static_cast<std::size_t>(e)]
                     : std::string_view{"invalid"};
}

// ---- little-endian writer / reader -------------------------------------------------------

class Writer {
 public:
  constexpr explicit Writer(std::span<std::uint8_t> out) : out_(out) {}

  template <class T>
  requires std::is_integral_v<T>
  constexpr void put(T v) {
    using U = std::make_unsigned_t<T>;
    const auto u = static_cast<U>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      put_byte(static_cast<std::uint8_t>((u >> (8U * i)) & 0xFFU));
    }
  }
  constexpr void put_byte(std::uint8_t b) {
    if (pos_ < out_.size()) {
      out_[pos_] = b;
    } else {
      overflow_ = true;
    }
    ++pos_;
  }
  [[nodiscard]] constexpr std::size_t size() const { return pos_; }
  [[nodiscard]] constexpr bool overflow() const { return overflow_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool overflow_ = false;
};

class Reader {
 public:
  constexpr explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}

  template <class T>
  requires std::is_integral_v<T>
  [[nodiscard]] constexpr bool get(T& v) {
    using U = std::make_unsigned_t<T>;
    if (remaining() < sizeof(T)) return false;
    U u = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      u = static_cast<U>(u | static_cast<U>(static_cast<U>(in_[pos_ + i]) << (8U * i)));
    }
    pos_ += sizeof(T);
    v = static_cast<T>(u);
    return true;
  }
  [[nodiscard]] constexpr std::size_t remaining() const { return in_.size() - pos_; }
  [[nodiscard]] constexpr std::size_t position() const { return pos_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

// ---- wire types --------------------------------------------------------------------------
// WireType<T> gives, for each C++ field type, its encoded size bounds, its name in the spec
// and its encode/decode. Supported: bool (u8 0/1), integers, wire enums (their underlying
// integer), std::array<T, N> of those, Bytes<N>.

template <class T>
struct WireType;

template <class T>
requires std::is_integral_v<T> &&(!std::is_same_v<T, bool>)struct WireType<T> {
  static constexpr std::size_t kMinSize = sizeof(T);
  static constexpr std::size_t kMaxSize = sizeof(T);
  static constexpr std::string_view name() {
    if constexpr (std::is_signed_v<T>) {
      constexpr std::array<std::string_view, 9> n{"", "i8", "i16", "", "i32", "", "", "", "i64"};
      return n[sizeof(T)];
    } else {
      constexpr std::array<std::string_view, 9> n{"", "u8", "u16", "", "u32", "", "", "", "u64"};
      return n[sizeof(T)];
    }
  }
  static constexpr void write(Writer& w, T v) { w.put(v); }
  static constexpr Error read(Reader& r, T& v) { return r.get(v) ? Error::ok : Error::truncated; }
};

template <>
struct WireType<bool> {
  static constexpr std::size_t kMinSize = 1;
  static constexpr std::size_t kMaxSize = 1;
  static constexpr std::string_view name() { return "bool"; }
  static constexpr void write(Writer& w, bool v) { w.put_byte(v ? 1U : 0U); }
  static constexpr Error read(Reader& r, bool& v) {
    std::uint8_t b = 0;
    if (!r.get(b)) return Error::truncated;
    if (b > 1U) return Error::out_of_range;
    v = b == 1U;
    return Error::ok;
  }
};

template <WireEnum E>
struct WireType<E> {
  using U = std::underlying_type_t<E>;
  static constexpr std::size_t kMinSize = sizeof(U);
  static constexpr std::size_t kMaxSize = sizeof(U);
  static constexpr std::string_view name() { return EnumTraits<E>::kName; }
  static constexpr void write(Writer& w, E v) { w.put(static_cast<U>(v)); }
  static constexpr Error read(Reader& r, E& v) {
    U u = 0;
    if (!r.get(u)) return Error::truncated;
    const auto e = static_cast<E>(u);
    if (!is_valid(e)) return Error::out_of_range;
    v = e;
    return Error::ok;
  }
};

template <class T, std::size_t N>
struct WireType<std::array<T, N>> {
  static constexpr std::size_t kMinSize = WireType<T>::kMinSize * N;
  static constexpr std::size_t kMaxSize = WireType<T>::kMaxSize * N;
  static constexpr std::size_t kCount = N;
  static constexpr std::string_view name() { return WireType<T>::name(); }
  static constexpr void write(Writer& w, const std::array<T, N>& v) {
    for (const T& x : v)
      WireType<T>::write(w, x);
  }
  static constexpr Error read(Reader& r, std::array<T, N>& v) {
    for (T& x : v) {
      const Error e = WireType<T>::read(r, x);
      if (e != Error::ok) return e;
    }
    return Error::ok;
  }
};

template <std::size_t N>
struct WireType<Bytes<N>> {
  static constexpr std::size_t kMinSize = 1;
  static constexpr std::size_t kMaxSize = 1 + N;
  static constexpr std::size_t kCapacity = N;
  static constexpr std::string_view name() { return "bytes"; }
  static constexpr void write(Writer& w, const Bytes<N>& v) {
    const std::uint8_t n = v.size <= N ? v.size : static_cast<std::uint8_t>(N);
    w.put_byte(n);
    for (std::size_t i = 0; i < n; ++i)
      w.put_byte(v.data[i]);
  }
  static constexpr Error read(Reader& r, Bytes<N>& v) {
    std::uint8_t n = 0;
    if (!r.get(n)) return Error::truncated;
    if (n > N) return Error::out_of_range;
    if (r.remaining() < n) return Error::truncated;
    v.data = {};
    for (std::size_t i = 0; i < n; ++i) {
      std::uint8_t b = 0;
      (void)r.get(b);
      v.data[i] = b;
    }
    v.size = n;
    return Error::ok;
  }
};

/// A type usable as a field: has a WireType specialisation.
template <class T>
concept WireField = requires {
  WireType<T>::kMaxSize;
};

}  // namespace headlink
