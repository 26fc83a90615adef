// CDR, the encoding of ROS 2 messages on DDS and in rosbag2's MCAP files (message encoding
// "cdr"): a 4-byte encapsulation header (00 01 00 00: plain CDR, little-endian), then the fields
// in definition order, each primitive aligned to its size counted from the end of the header,
// strings as a uint32 length that counts a closing NUL then the bytes and the NUL, sequences as a
// uint32 count then the elements, fixed arrays as their elements. Derived from fields.hpp, like
// the schema, so the bytes and the schema text agree.
//
// cdr_decode reads untrusted bytes (a recording, a peer): every length is checked against what
// is left before anything is allocated, and a short, oversized or otherwise malformed buffer is
// refused with CdrError naming the field and the offset.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "vergence/topics/fields.hpp"
#include "vergence/topics/schema.hpp"

namespace vergence::topics {

class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace cdr_detail {

class Writer {
 public:
  Writer() { out_ = {0x00, 0x01, 0x00, 0x00}; }
  std::vector<std::uint8_t> take() { return std::move(out_); }

  template <class T>
  void value(const T& v) {
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_arithmetic_v<U>) {
      primitive(v);
    } else if constexpr (std::is_same_v<U, std::string>) {
      primitive(static_cast<std::uint32_t>(v.size() + 1));
      bytes(reinterpret_cast<const std::uint8_t*>(v.data()), v.size());
      out_.push_back(0);
    } else if constexpr (std::is_same_v<U, SharedBytes>) {
      primitive(static_cast<std::uint32_t>(v.size));
      bytes(v.data, v.size);
    } else if constexpr (detail::IsArray<U>::value) {
      for (const auto& e : v)
        value(e);
    } else if constexpr (detail::IsVector<U>::value) {
      primitive(static_cast<std::uint32_t>(v.size()));
      if constexpr (std::is_same_v<typename U::value_type, bool>) {
        for (const bool e : v)
          primitive(e);
      } else {
        for (const auto& e : v)
          value(e);
      }
    } else {
      fields(v, [this](std::string_view, const auto& f) { this->value(f); });
    }
  }

 private:
  template <class T>
  void primitive(T v) {
    align(sizeof(T));
    if constexpr (std::is_same_v<T, bool>) {
      out_.push_back(v ? 1 : 0);
    } else {
      std::uint8_t b[sizeof(T)];
      std::memcpy(b, &v, sizeof(T));  // little-endian host (x86-64, aarch64)
      out_.insert(out_.end(), b, b + sizeof(T));
    }
  }
  void bytes(const std::uint8_t* p, std::size_t n) {
    if (n > 0) out_.insert(out_.end(), p, p + n);
  }
  void align(std::size_t n) {
    while ((out_.size() - 4) % n != 0)
      out_.push_back(0);
  }
  std::vector<std::uint8_t> out_;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {
    if (in.size() < 4) throw CdrError{"cdr: " + std::to_string(in.size()) + " bytes, no header"};
    if (in[0] != 0x00 || in[1] != 0x01)
      throw CdrError{"cdr: encapsulation " + std::to_string(in[0]) + " " + std::to_string(in[1]) +
                     " is not plain little-endian CDR (00 01)"};
    at_ = 4;
  }
  std::size_t offset() const { return at_; }

  template <class T>
  void value(T& v, std::string_view name) {
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_arithmetic_v<U>) {
      primitive(v, name);
    } else if constexpr (std::is_same_v<U, std::string>) {
      std::uint32_t n = 0;
      primitive(n, name);
      if (n == 0) fail(name, "a string's length counts its closing NUL and cannot be 0");
      need(n, name);
      if (in_[at_ + n - 1] != 0) fail(name, "a string without its closing NUL");
      v.assign(reinterpret_cast<const char*>(in_.data() + at_), n - 1);
      at_ += n;
    } else if constexpr (std::is_same_v<U, SharedBytes>) {
      std::uint32_t n = 0;
      primitive(n, name);
      need(n, name);
      v = SharedBytes::copy_of(in_.data() + at_, n);
      at_ += n;
    } else if constexpr (detail::IsArray<U>::value) {
      for (auto& e : v)
        value(e, name);
    } else if constexpr (detail::IsVector<U>::value) {
      std::uint32_t n = 0;
      primitive(n, name);
      // Every element takes at least one byte: a count beyond what is left is refused before
      // anything is allocated.
      if (n > in_.size() - at_)
        fail(name, "a sequence of " + std::to_string(n) + " elements in " +
                       std::to_string(in_.size() - at_) + " bytes");
      v.clear();
      v.resize(n);
      if constexpr (std::is_same_v<typename U::value_type, bool>) {
        for (std::uint32_t i = 0; i < n; ++i) {
          bool b = false;
          primitive(b, name);
          v[i] = b;
        }
      } else {
        for (auto& e : v)
          value(e, name);
      }
    } else {
      fields(v, [this](std::string_view field, auto& f) { this->value(f, field); });
    }
  }

 private:
  [[noreturn]] void fail(std::string_view name, const std::string& what) const {
    throw CdrError{"cdr: field '" + std::string{name} + "' at offset " + std::to_string(at_) +
                   ": " + what};
  }
  void need(std::size_t n, std::string_view name) const {
    if (n > in_.size() - at_)
      fail(name,
           "needs " + std::to_string(n) + " bytes, " + std::to_string(in_.size() - at_) + " left");
  }
  template <class T>
  void primitive(T& v, std::string_view name) {
    const std::size_t pad = (sizeof(T) - (at_ - 4) % sizeof(T)) % sizeof(T);
    need(pad + sizeof(T), name);
    at_ += pad;
    if constexpr (std::is_same_v<T, bool>) {
      if (in_[at_] > 1) fail(name, "a bool of " + std::to_string(in_[at_]));
      v = in_[at_] != 0;
    } else {
      std::memcpy(&v, in_.data() + at_, sizeof(T));
    }
    at_ += sizeof(T);
  }

  std::span<const std::uint8_t> in_;
  std::size_t at_ = 0;
};

}  // namespace cdr_detail

// The message as a CDR buffer (with its encapsulation header).
template <RosMessage T>
std::vector<std::uint8_t> cdr_encode(const T& message) {
  cdr_detail::Writer w;
  w.value(message);
  return w.take();
}

// The message in a CDR buffer. Bytes left after the last field (a writer's padding up to 4
// bytes) are accepted; more are refused. Throws CdrError.
template <RosMessage T>
T cdr_decode(std::span<const std::uint8_t> bytes) {
  cdr_detail::Reader r{bytes};
  T m{};
  r.value(m, short_type_name(T::kRosType));
  if (bytes.size() - r.offset() >= 4)
    throw CdrError{"cdr: " + std::to_string(bytes.size() - r.offset()) +
                   " bytes after the end of " + std::string{T::kRosType}};
  return m;
}

}  // namespace vergence::topics
