#include "vergence/emulator/flash.hpp"

#include <algorithm>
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
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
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
