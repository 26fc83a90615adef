#include "sim_flash.hpp"

namespace vergence::boot::test {

namespace {
constexpr std::uint32_t kSector4 = 0x0801'0000u, kSector5 = 0x0802'0000u;
}

SimFlash::Outcome SimFlash::consume() {
  if (dead_) return Outcome::no_power;
  ++operations_;
  if (ops_left_ < 0) return Outcome::complete;
  if (ops_left_ == 0) {
    dead_ = true;
    return Outcome::cut_half_way;
  }
  --ops_left_;
  return Outcome::complete;
}

bool SimFlash::erase_sector(std::uint32_t sector_base) {
  std::uint32_t size = 0;
  if (sector_base == kSector4) size = 64u * 1024u;
  if (sector_base == kSector5) size = 128u * 1024u;
  if (size == 0 || sector_base < base_ || sector_base - base_ + size > bytes_.size()) return false;
  const std::size_t at = sector_base - base_;
  const Outcome o = consume();
  if (o == Outcome::no_power) return false;
  // A cut during the erase leaves the sector half erased.
  const std::size_t n = o == Outcome::complete ? size : size / 2;
  for (std::size_t i = 0; i < n; ++i)
    bytes_[at + i] = 0xFF;
  if (o == Outcome::complete) erased_sectors.push_back(sector_base);
  return o == Outcome::complete;
}

bool SimFlash::program(std::uint32_t address, std::span<const std::uint8_t> data) {
  if (address % 4 != 0 || data.size() % 4 != 0) return false;
  if (address < base_ || address - base_ + data.size() > bytes_.size()) return false;
  const std::size_t at = address - base_;
  for (std::size_t w = 0; w < data.size(); w += 4) {
    bool erased = true;
    for (std::size_t k = 0; k < 4; ++k)
      erased = erased && bytes_[at + w + k] == 0xFF;
    if (!erased) return false;  // programming a written word: PGSERR on the real part
  }
  const Outcome o = consume();
  if (o == Outcome::no_power) return false;
  // A cut during programming leaves the first half of the words written.
  const std::size_t n = o == Outcome::complete ? data.size() : (data.size() / 8) * 4;
  for (std::size_t i = 0; i < n; ++i)
    bytes_[at + i] &= data[i];
  return o == Outcome::complete;
}

std::span<const std::uint8_t> SimFlash::read(std::uint32_t address, std::size_t bytes) const {
  if (address < base_ || address - base_ > bytes_.size() ||
      bytes > bytes_.size() - (address - base_)) {
    return {};
  }
  return {bytes_.data() + (address - base_), bytes};
}

}  // namespace vergence::boot::test
