#include "vergence/emulator/flash.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace vergence::emulator {

SimulatedFlash::SimulatedFlash(std::size_t size_bytes, std::filesystem::path backing_file)
    : bytes_(size_bytes, 0xFF), backing_file_(std::move(backing_file)) {
  if (backing_file_.empty()) return;
  std::ifstream in(backing_file_, std::ios::binary);
  if (!in) return;  // first run: starts erased
  const std::vector<char> stored{std::istreambuf_iterator<char>(in),
                                 std::istreambuf_iterator<char>()};
  if (stored.size() != bytes_.size()) {
    throw std::runtime_error(backing_file_.string() + ": flash image has " +
                             std::to_string(stored.size()) + " bytes, expected " +
                             std::to_string(bytes_.size()) + " (delete it to start erased)");
  }
  std::transform(stored.begin(), stored.end(), bytes_.begin(),
                 [](char c) { return static_cast<std::uint8_t>(c); });
}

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
  if (backing_file_.empty()) return;
  std::ofstream out(backing_file_, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes_.data()),
            static_cast<std::streamsize>(bytes_.size()));
}

}  // namespace vergence::emulator
