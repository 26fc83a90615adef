// Simulated NOR flash with the rules of the STM32F4's: erased bytes read 0xFF, programming can
// only clear bits and only into erased bytes, erase works on a whole sector. Used for the
// firmware's parameter sector (fw::ParamFlash) and for the bootloader's application area. Its
// contents survive emulated resets; with a backing file they survive emulator runs too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "vergence/fw/hal.hpp"

namespace vergence::emulator {

// A flash area's backing file: its bytes if the file exists (it must have exactly `bytes`;
// otherwise std::runtime_error names the file, `what` it holds and both sizes), else erased
// bytes. store_flash_file() writes it back crash-safely: a new file beside it (FILE.new),
// fsynced and renamed over FILE, so FILE holds the old or the new bytes whenever the process
// dies; it throws std::runtime_error naming the file when the disk refuses.
std::vector<std::uint8_t> load_flash_file(const std::filesystem::path& file, std::size_t bytes,
                                          const char* what);
void store_flash_file(const std::filesystem::path& file, std::span<const std::uint8_t> bytes);

class SimulatedFlash final : public fw::ParamFlash {
 public:
  // A sector of `size_bytes`, erased. With a `backing_file`, its contents are loaded from the
  // file when it exists (and has the right size) and written back after every erase or write.
  explicit SimulatedFlash(std::size_t size_bytes, std::filesystem::path backing_file = {});

  std::size_t size_bytes() const override { return bytes_.size(); }
  bool read(std::size_t offset, std::span<std::uint8_t> out) override;
  bool erase() override;
  bool write(std::size_t offset, std::span<const std::uint8_t> data) override;

  std::span<const std::uint8_t> contents() const { return bytes_; }
  std::uint32_t erase_count() const { return erase_count_; }
  std::uint32_t failed_writes() const { return failed_writes_; }

 private:
  void persist() const;

  std::vector<std::uint8_t> bytes_;
  std::filesystem::path backing_file_;
  std::uint32_t erase_count_ = 0;
  std::uint32_t failed_writes_ = 0;
};

}  // namespace vergence::emulator
