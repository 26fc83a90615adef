// The head controller's bootloader, emulated: the application slot of the STM32F405's flash
// (sectors 4 and 5, vergence/board/flash_layout.hpp) with NOR rules, and the bootloader's
// headlink server (firmware/boot: the same Updater and Server code the board runs) as a
// Firmware the emulator runs instead of the application when
//   - the application asked for it (BootEnter: a request that survives a reset, not a power
//     loss, as the board's boot request word in SRAM), or
//   - the slot does not hold a valid image (never programmed, or an update was interrupted).
// The emulator cannot execute the ARM code an image holds: after a successful update it boots
// the firmware core again, reporting the version in the image's header, so that the host's
// updater is tested end to end (erase, write, verify, jump, the version check after reboot).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "headlink/image.hpp"
#include "vergence/boot/server.hpp"
#include "vergence/boot/updater.hpp"
#include "vergence/emulator/firmware.hpp"

namespace vergence::emulator {

// The application slot's flash: erased bytes read 0xFF, programming only into erased words,
// erase by whole sector. With a backing file, the slot survives emulator runs: the file is
// replaced crash-safely (store_flash_file), at every erase, when the header is programmed, every
// kProgramsPerStore programs and at a clean exit, so a killed emulator restarts with the slot as
// it was at one of those moments (the old image, the new one, or an interrupted update that the
// bootloader takes again), never a truncated file.
class SlotFlash final : public boot::FlashDevice {
 public:
  explicit SlotFlash(std::filesystem::path backing_file = {});
  ~SlotFlash();
  SlotFlash(const SlotFlash&) = delete;
  SlotFlash& operator=(const SlotFlash&) = delete;

  bool erase_sector(std::uint32_t sector_base) override;
  bool program(std::uint32_t address, std::span<const std::uint8_t> data) override;
  std::span<const std::uint8_t> read(std::uint32_t address, std::size_t bytes) const override;

  std::uint32_t erase_count() const { return erase_count_; }
  std::uint32_t program_count() const { return program_count_; }

 private:
  // Programs between two stores of the backing file (each store is written, fsynced and renamed
  // over the file: ~13 ms on a disk, too slow for every 128-byte chunk).
  static constexpr std::uint32_t kProgramsPerStore = 64;

  void persist();

  std::vector<std::uint8_t> bytes_;
  std::filesystem::path backing_file_;
  std::uint32_t erase_count_ = 0;
  std::uint32_t program_count_ = 0;
  std::uint32_t unstored_programs_ = 0;
};

// The updater's view of the head controller's slot (its sectors and the RAM the vector table's
// stack pointer must point into).
boot::UpdaterConfig head_controller_updater_config();

// The image the emulator's factory programs into an empty slot, so that a fresh emulator
// starts its application: a minimal vector table and filler, stamped with `version` and the
// name "vergence-hil".
std::vector<std::uint8_t> stand_in_image(headlink::image::Version version);

// Writes `image` through the updater (erase, write, verify), as a host would. False if any step
// fails.
bool program_image(boot::Updater& updater, std::span<const std::uint8_t> image);

// The bootloader as the emulator runs it: boot::Server on the HAL's transport.
class BootloaderFirmware final : public Firmware, private boot::ReplySink {
 public:
  BootloaderFirmware(fw::Hal& hal, SlotFlash& slot, const headlink::Hello& hello);

  void servo_tick() override;
  void poll() override;
  ResetRequest reset_request() const override { return reset_; }

 private:
  void send(const headlink::Hello& m) override { send_message(m); }
  void send(const headlink::BootAck& m) override { send_message(m); }
  void send(const headlink::Ack& m) override { send_message(m); }
  void send(const headlink::NodeStatus& m) override { send_message(m); }
  template <class M>
  void send_message(const M& m);

  fw::Hal hal_;
  boot::Updater updater_;
  boot::Server server_;
  ResetRequest reset_ = ResetRequest::none;
};

}  // namespace vergence::emulator
