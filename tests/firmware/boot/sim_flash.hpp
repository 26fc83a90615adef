// A simulated STM32F405 flash for the bootloader tests: the application slot's two sectors,
// erase to 0xFF, programming that can only clear bits (and refuses to program unerased words,
// like the real controller's PGSERR), and a power cut after a chosen number of operations.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "vergence/boot/updater.hpp"

namespace vergence::boot::test {

class SimFlash final : public FlashDevice {
 public:
  SimFlash(std::uint32_t base, std::uint32_t bytes) : base_(base), bytes_(bytes, 0xFF) {}

  bool erase_sector(std::uint32_t sector_base) override;
  bool program(std::uint32_t address, std::span<const std::uint8_t> data) override;
  std::span<const std::uint8_t> read(std::uint32_t address, std::size_t bytes) const override;

  /// After `ops` more successful erase/program operations, the power fails: the next one
  /// stops half-way (an erase leaves half the sector, a program writes half the words) and
  /// every later one fails.
  void cut_power_after(int ops) {
    ops_left_ = ops;
    dead_ = false;
  }
  void restore_power() {
    ops_left_ = -1;
    dead_ = false;
  }
  [[nodiscard]] int operations() const { return operations_; }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

  std::vector<std::uint32_t> erased_sectors;  ///< in order

 private:
  enum class Outcome { complete, cut_half_way, no_power };
  Outcome consume();
  std::uint32_t base_;
  std::vector<std::uint8_t> bytes_;
  int ops_left_ = -1;
  bool dead_ = false;
  int operations_ = 0;
};

}  // namespace vergence::boot::test
