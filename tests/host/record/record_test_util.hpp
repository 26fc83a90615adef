// Helpers of the record tests: a scratch folder per test, whole files in and out, and a small
// hand encoder of MCAP records — independent of the library's own — to build files the writer
// would never write (unknown opcodes, records outside chunks, no summary).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/record/format.hpp"

namespace vergence::record::test {

using Bytes = std::vector<std::uint8_t>;

inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string{info->test_suite_name()} + "." + info->name();
  for (auto& c : name)
    if (c == '/') c = '_';
  const auto dir = std::filesystem::temp_directory_path() / "vergence-record-tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline Bytes read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& path, const Bytes& bytes, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}
inline void write_bytes(const std::filesystem::path& path, const Bytes& bytes) {
  write_bytes(path, bytes, bytes.size());
}

// Little-endian MCAP fields, by hand.
struct Enc {
  Bytes b;
  Enc& u8(std::uint8_t v) {
    b.push_back(v);
    return *this;
  }
  Enc& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i)
      b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Enc& u16(std::uint16_t v) { return le(v, 2); }
  Enc& u32(std::uint32_t v) { return le(v, 4); }
  Enc& u64(std::uint64_t v) { return le(v, 8); }
  Enc& str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Enc& raw(const Bytes& bytes) {
    b.insert(b.end(), bytes.begin(), bytes.end());
    return *this;
  }
  // A whole record: opcode, uint64 length, content.
  Enc& record(std::uint8_t opcode, const Bytes& content) {
    u8(opcode);
    u64(content.size());
    return raw(content);
  }
};

// "none", "zstd", "lz4": the names of the tests run once per compression.
inline std::string compression_test_name(const ::testing::TestParamInfo<Compression>& info) {
  return info.param == Compression::none ? std::string{"none"}
                                         : std::string{compression_name(info.param)};
}

inline const Bytes kMagicBytes{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

}  // namespace vergence::record::test
