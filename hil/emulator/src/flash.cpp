#include "vergence/emulator/flash.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace vergence::emulator {

std::vector<std::uint8_t> load_flash_file(const std::filesystem::path& file, std::size_t bytes,
                                          const char* what) {
  std::vector<std::uint8_t> out(bytes, 0xFF);
  if (file.empty()) return out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;  // first run: starts erased
  const std::vector<char> stored{std::istreambuf_iterator<char>(in),
                                 std::istreambuf_iterator<char>()};
  if (stored.size() != bytes) {
    throw std::runtime_error(file.string() + ": " + what + " has " + std::to_string(stored.size()) +
                             " bytes, expected " + std::to_string(bytes) +
                             " (delete it to start erased)");
  }
  std::transform(stored.begin(), stored.end(), out.begin(),
                 [](char c) { return static_cast<std::uint8_t>(c); });
  return out;
}

void store_flash_file(const std::filesystem::path& file, std::span<const std::uint8_t> bytes) {
  if (file.empty()) return;
  // Crash-safe: the new content goes to a file beside it, reaches the disk, and is renamed over
  // the old one, so the file holds the old bytes or the new ones whenever the process dies
  // (kill -9 included), never a truncated mix.
  const std::filesystem::path tmp = file.string() + ".new";
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(file.string() + ": cannot store the emulated flash (" + what + ": " +
                             std::strerror(errno) + "); check the disk and the folder's rights");
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("open " + tmp.string());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      fail("write " + tmp.string());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("fsync " + tmp.string());
  }
  if (::close(fd) != 0) fail("close " + tmp.string());
  if (::rename(tmp.c_str(), file.c_str()) != 0) fail("rename " + tmp.string());
  // The rename itself reaches the disk with the folder's entry.
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

SimulatedFlash::SimulatedFlash(std::size_t size_bytes, std::filesystem::path backing_file)
    : bytes_(load_flash_file(backing_file, size_bytes, "flash image")),
      backing_file_(std::move(backing_file)) {}

bool SimulatedFlash::read(std::size_t offset, std::span<std::uint8_t> out) {
  if (offset > bytes_.size() || out.size() > bytes_.size() - offset) return false;
  std::copy_n(bytes_.begin() + static_cast<std::ptrdiff_t>(offset), out.size(), out.begin());
  return true;
}

bool SimulatedFlash::erase() {
  std::fill(bytes_.begin(), bytes_.end(), 0xFF);
  ++erase_count_;
  persist();
  return true;
}

bool SimulatedFlash::write(std::size_t offset, std::span<const std::uint8_t> data) {
  if (offset > bytes_.size() || data.size() > bytes_.size() - offset) {
    ++failed_writes_;
    return false;
  }
  const auto begin = bytes_.begin() + static_cast<std::ptrdiff_t>(offset);
  // Programming a byte that is not erased is a programming-sequence error on the STM32F4.
  if (!std::all_of(begin, begin + static_cast<std::ptrdiff_t>(data.size()),
                   [](std::uint8_t b) { return b == 0xFF; })) {
    ++failed_writes_;
    return false;
  }
  std::copy(data.begin(), data.end(), begin);
  persist();
  return true;
}

void SimulatedFlash::persist() const {
  store_flash_file(backing_file_, bytes_);
}

}  // namespace vergence::emulator
