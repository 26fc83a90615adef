// Flash and RAM layout of the head controller (STM32F405, 1 MiB flash in 12 sectors, RM0090
// §3.3 table 5). ld/layout.ld states the same numbers for the linker; a host test
// (tests/firmware/board/flash_layout_test.cpp) checks that the two agree.
//
//   0x0800'0000  sectors 0-1   32 KiB   bootloader
//   0x0800'8000  sector 2      16 KiB   parameters, copy A
//   0x0800'C000  sector 3      16 KiB   parameters, copy B
//   0x0801'0000  sectors 4-5  192 KiB   application slot: image header area, then the image
//   0x0804'0000  sectors 6-11 768 KiB   unused
//
//   0x2000'0000  16 bytes of SRAM that no start-up code touches: the boot request word that the
//                application leaves for the bootloader before a reset (BootRequest).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "headlink/image.hpp"

namespace vergence::board::layout {

inline constexpr std::uint32_t kFlashBase = 0x0800'0000u;
inline constexpr std::uint32_t kFlashBytes = 1024u * 1024u;
inline constexpr std::uint32_t kSramBase = 0x2000'0000u;
inline constexpr std::uint32_t kSramBytes = 128u * 1024u;
inline constexpr std::uint32_t kCcmBase = 0x1000'0000u;
inline constexpr std::uint32_t kCcmBytes = 64u * 1024u;

inline constexpr std::uint32_t kBootBase = 0x0800'0000u;
inline constexpr std::uint32_t kBootBytes = 32u * 1024u;
inline constexpr std::uint32_t kParamsABase = 0x0800'8000u;
inline constexpr std::uint32_t kParamsBBase = 0x0800'C000u;
inline constexpr std::uint32_t kParamsBytes = 16u * 1024u;
inline constexpr std::uint32_t kAppSlotBase = 0x0801'0000u;
inline constexpr std::uint32_t kAppSlotBytes = 192u * 1024u;
inline constexpr std::uint32_t kAppVectorsBase =
    kAppSlotBase + static_cast<std::uint32_t>(headlink::image::kHeaderAreaBytes);

// Budgets the build enforces for the application (CMake checks the linked ELF).
inline constexpr std::uint32_t kAppFlashBudgetBytes = 128u * 1024u;
inline constexpr std::uint32_t kAppRamBudgetBytes = 64u * 1024u;

inline constexpr std::uint32_t kBootRequestAddress = kSramBase;
inline constexpr std::uint32_t kBootRequestBytes = 16;

inline constexpr headlink::image::Slot kAppSlot{headlink::image::BoardId::stm32f405_head_controller,
                                                kAppSlotBase, kAppSlotBytes};

struct Sector {
  std::uint8_t number;
  std::uint32_t base;
  std::uint32_t bytes;
};

inline constexpr std::array<Sector, 12> kSectors{{
    {0, 0x0800'0000u, 16u * 1024u},
    {1, 0x0800'4000u, 16u * 1024u},
    {2, 0x0800'8000u, 16u * 1024u},
    {3, 0x0800'C000u, 16u * 1024u},
    {4, 0x0801'0000u, 64u * 1024u},
    {5, 0x0802'0000u, 128u * 1024u},
    {6, 0x0804'0000u, 128u * 1024u},
    {7, 0x0806'0000u, 128u * 1024u},
    {8, 0x0808'0000u, 128u * 1024u},
    {9, 0x080A'0000u, 128u * 1024u},
    {10, 0x080C'0000u, 128u * 1024u},
    {11, 0x080E'0000u, 128u * 1024u},
}};

/// The sector that holds `address`, if it is in flash.
constexpr std::optional<Sector> sector_of(std::uint32_t address) {
  for (const Sector& s : kSectors) {
    if (address >= s.base && address - s.base < s.bytes) return s;
  }
  return std::nullopt;
}

/// True when [address, address + bytes) lies inside [base, base + region_bytes).
constexpr bool within(std::uint32_t address, std::uint32_t bytes, std::uint32_t base,
                      std::uint32_t region_bytes) {
  return address >= base && bytes <= region_bytes && address - base <= region_bytes - bytes;
}

static_assert(sector_of(kAppSlotBase)->number == 4);
static_assert(sector_of(kAppSlotBase + kAppSlotBytes - 1)->number == 5);
static_assert(sector_of(kParamsABase)->number == 2 && sector_of(kParamsBBase)->number == 3);
static_assert(kBootBase + kBootBytes == kParamsABase);
static_assert(kAppVectorsBase % 512 == 0, "vector table alignment (VTOR)");
// The host checks images against headlink's table of boards: it must describe this board.
static_assert(headlink::image::kHeadControllerTarget.slot.board == kAppSlot.board &&
                  headlink::image::kHeadControllerTarget.slot.address == kAppSlot.address &&
                  headlink::image::kHeadControllerTarget.slot.capacity == kAppSlot.capacity &&
                  headlink::image::kHeadControllerTarget.ram_base == kSramBase &&
                  headlink::image::kHeadControllerTarget.ram_bytes == kSramBytes,
              "headlink/image.hpp's kHeadControllerTarget and this layout disagree");

}  // namespace vergence::board::layout
