// Reading a whole config or map file (scenario, plan, world, head, map YAML, map image) the one
// safe way: only a regular file, and only up to a stated size. Without it `--scenario /dev/zero`
// reads until memory runs out and a FIFO blocks the reader forever.
//
// hil/ may not include host/ headers; hil/plant/include/vergence/plant/read_file.hpp is its twin.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace vergence::common {

// The size bound of a YAML config or map file: far above any real one (the largest in config/
// is a few kB), far below what would hurt.
inline constexpr std::uintmax_t kMaxYamlFileBytes = 16U << 20U;  // 16 MiB

// The text of a file, or why it cannot be read.
struct FileText {
  bool ok = false;
  std::string text;   // the whole file when ok
  std::string error;  // otherwise: what is wrong, without the file name (the caller names it)
};

// A human size: "16 MiB", "300 kB", "12 bytes".
inline std::string describe_bytes(std::uintmax_t bytes) {
  if (bytes >= (1U << 20U) && bytes % (1U << 20U) == 0)
    return std::to_string(bytes >> 20U) + " MiB";
  if (bytes >= 10000) return std::to_string(bytes / 1000) + " kB";
  return std::to_string(bytes) + " bytes";
}

// Reads `path` whole when it is a regular file (a symlink to one is fine) of at most `max_bytes`.
// A FIFO, a device, a folder or a socket is refused without being opened, so nothing blocks;
// a file that grows past the bound while it is read is refused too.
inline FileText read_file_bounded(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  FileText out;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    out.error = "does not exist (cannot open it)";
    return out;
  }
  if (!fs::is_regular_file(st)) {
    const char* kind = fs::is_directory(st)        ? "a folder"
                       : fs::is_fifo(st)           ? "a FIFO"
                       : fs::is_character_file(st) ? "a character device"
                       : fs::is_block_file(st)     ? "a block device"
                       : fs::is_socket(st)         ? "a socket"
                                                   : "not a regular file";
    out.error = std::string("is ") + kind + ", not a regular file; give the path of a file";
    return out;
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) {
    out.error = "cannot read its size: " + ec.message();
    return out;
  }
  const std::string limit = "files of this kind are at most " + describe_bytes(max_bytes);
  if (size > max_bytes) {
    out.error = "is " + describe_bytes(size) + "; " + limit;
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.error = "cannot open the file for reading (check its permissions)";
    return out;
  }
  out.text.resize(static_cast<std::size_t>(size));
  in.read(out.text.data(), static_cast<std::streamsize>(size));
  out.text.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) {
    out.error = "read failed";
    return out;
  }
  if (in && in.peek() != std::char_traits<char>::eof()) {
    out.error = "grew while being read; " + limit;
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace vergence::common
