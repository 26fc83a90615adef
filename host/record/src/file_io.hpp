// The file under a Writer and a Reader: POSIX descriptors, so that a full disk or a failed
// sync is seen where it happens and reported with the file's name and errno's words.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace vergence::record::detail {

// Buffered output that knows its position and keeps a running CRC of what it wrote since
// restart_crc() (MCAP's data section and summary CRCs).
class FileOutput {
 public:
  explicit FileOutput(const std::filesystem::path& path);
  ~FileOutput();
  FileOutput(const FileOutput&) = delete;
  FileOutput& operator=(const FileOutput&) = delete;

  void write(std::span<const std::uint8_t> bytes);
  void flush();  // to the kernel
  void sync();   // flush, then fdatasync: on the disk
  void close();  // flush and close; RecordError if the kernel reports a late failure

  std::uint64_t position() const { return position_; }
  std::uint32_t crc() const { return crc_; }
  void restart_crc() { crc_ = 0; }

 private:
  [[noreturn]] void fail(const std::string& what, int error) const;
  void write_out(std::span<const std::uint8_t> bytes);

  std::string name_;
  int fd_ = -1;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t position_ = 0;  // bytes written, buffered ones included
  std::uint64_t written_ = 0;   // bytes handed to the kernel
  std::uint32_t crc_ = 0;
};

// Positioned reads of a file opened for reading.
class FileInput {
 public:
  explicit FileInput(const std::filesystem::path& path);
  ~FileInput();
  FileInput(const FileInput&) = delete;
  FileInput& operator=(const FileInput&) = delete;

  std::uint64_t size() const { return size_; }
  const std::string& name() const { return name_; }
  // Exactly n bytes at offset; the caller has checked offset + n <= size().
  std::vector<std::uint8_t> read(std::uint64_t offset, std::uint64_t n) const;
  void read_into(std::uint64_t offset, std::span<std::uint8_t> out) const;

 private:
  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace vergence::record::detail
