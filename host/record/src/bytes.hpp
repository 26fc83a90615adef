// Little-endian fields in and out of byte buffers, the MCAP way (spec, "Serialization"):
// strings and byte strings with a uint32 length, maps and arrays with a uint32 byte length.
//
// ByteReader reads untrusted bytes: every length is checked against what is left before
// anything is allocated, and a short or malformed field is a RecordError naming the place
// ("run.mcap: offset 1234: ...").
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "vergence/record/error.hpp"

namespace vergence::record::detail {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  template <class T>
  requires std::is_unsigned_v<T>
  void integer(T v) {
    std::uint8_t b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    out_.insert(out_.end(), b, b + sizeof(T));
  }
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { integer(v); }
  void u32(std::uint32_t v) { integer(v); }
  void u64(std::uint64_t v) { integer(v); }
  void raw(std::span<const std::uint8_t> bytes) {
    out_.insert(out_.end(), bytes.begin(), bytes.end());
  }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  // A field with a uint32 byte length in front (maps, arrays): write the length as 0, fill,
  // then patch it.
  std::size_t begin_length32() {
    const std::size_t at = out_.size();
    u32(0);
    return at;
  }
  void end_length32(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(out_.size() - at - 4);
    for (std::size_t i = 0; i < 4; ++i)
      out_[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  std::size_t size() const { return out_.size(); }

 private:
  std::vector<std::uint8_t>& out_;
};

class ByteReader {
 public:
  // `where` begins every error ("run.mcap: " or "run.mcap: chunk at offset 99, uncompressed "),
  // `base` is the offset of bytes[0] in what `where` names.
  ByteReader(std::span<const std::uint8_t> bytes, std::string_view where, std::uint64_t base)
      : in_(bytes), where_(where), base_(base) {}

  std::size_t position() const { return at_; }
  std::size_t remaining() const { return in_.size() - at_; }
  bool empty() const { return at_ == in_.size(); }
  std::uint64_t offset() const { return base_ + at_; }

  template <class T>
  requires std::is_unsigned_v<T> T integer(std::string_view field) {
    need(sizeof(T), field);
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v = static_cast<T>(v | static_cast<T>(static_cast<T>(in_[at_ + i]) << (8 * i)));
    at_ += sizeof(T);
    return v;
  }
  std::uint8_t u8(std::string_view field) { return integer<std::uint8_t>(field); }
  std::uint16_t u16(std::string_view field) { return integer<std::uint16_t>(field); }
  std::uint32_t u32(std::string_view field) { return integer<std::uint32_t>(field); }
  std::uint64_t u64(std::string_view field) { return integer<std::uint64_t>(field); }

  std::span<const std::uint8_t> bytes(std::uint64_t n, std::string_view field) {
    need(n, field);
    const auto out = in_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return out;
  }
  std::span<const std::uint8_t> rest() { return bytes(remaining(), "data"); }
  std::string string(std::string_view field) {
    const std::uint32_t n = u32(field);
    const auto b = bytes(n, field);
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  // The bytes of a field with a uint32 byte length (a map, an array), as a reader of their own.
  ByteReader length32(std::string_view field) {
    const std::uint32_t n = u32(field);
    const std::uint64_t at = offset();
    return ByteReader{bytes(n, field), where_, at};
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw RecordError{std::string{where_} + "offset " + std::to_string(offset()) + ": " + what};
  }

 private:
  void need(std::uint64_t n, std::string_view field) const {
    if (n > remaining())
      fail(std::string{field} + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left in the record");
  }

  std::span<const std::uint8_t> in_;
  std::string_view where_;
  std::uint64_t base_ = 0;
  std::size_t at_ = 0;
};

}  // namespace vergence::record::detail
