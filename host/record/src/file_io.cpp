#include "file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "crc.hpp"
#include "vergence/record/error.hpp"

namespace vergence::record::detail {

namespace {
// Small records (schemas, message indexes, the summary) are gathered to this size before a
// write(2); a chunk's bulk goes straight out.
constexpr std::size_t kBufferBytes = 64 * 1024;
}  // namespace

FileOutput::FileOutput(const std::filesystem::path& path) : name_(path.string()) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot create the file", errno);
  buffer_.reserve(kBufferBytes);
}

FileOutput::~FileOutput() {
  if (fd_ >= 0) ::close(fd_);
}

void FileOutput::fail(const std::string& what, int error) const {
  throw RecordError{name_ + ": " + what + ": " + std::strerror(error)};
}

void FileOutput::write(std::span<const std::uint8_t> bytes) {
  crc_ = crc32_extend(crc_, bytes);
  position_ += bytes.size();
  if (buffer_.size() + bytes.size() <= kBufferBytes) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    return;
  }
  flush();
  if (bytes.size() >= kBufferBytes)
    write_out(bytes);
  else
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

void FileOutput::write_out(std::span<const std::uint8_t> bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write at offset " + std::to_string(written_), errno);
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
    written_ += static_cast<std::uint64_t>(n);
  }
}

void FileOutput::flush() {
  if (buffer_.empty()) return;
  write_out(buffer_);
  buffer_.clear();
}

void FileOutput::sync() {
  flush();
  // EINVAL: a file that cannot be synced (a pipe, /dev/null); nothing more can be done for it.
  if (::fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) fail("cannot sync", errno);
}

void FileOutput::close() {
  if (fd_ < 0) return;
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 && errno != EINTR) fail("cannot close", errno);
}

FileInput::FileInput(const std::filesystem::path& path) : name_(path.string()) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw RecordError{name_ + ": cannot open: " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int error = errno;
    ::close(fd_);
    throw RecordError{name_ + ": cannot stat: " + std::strerror(error)};
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw RecordError{name_ + ": not a regular file"};
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
}

FileInput::~FileInput() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<std::uint8_t> FileInput::read(std::uint64_t offset, std::uint64_t n) const {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n));
  read_into(offset, out);
  return out;
}

void FileInput::read_into(std::uint64_t offset, std::span<std::uint8_t> out) const {
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n =
        ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw RecordError{name_ + ": cannot read at offset " + std::to_string(offset + done) + ": " +
                        std::strerror(errno)};
    }
    if (n == 0)
      throw RecordError{name_ + ": ends at offset " + std::to_string(offset + done) +
                        " while reading (did the file shrink?)"};
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace vergence::record::detail
