// Firmware image format: the header that the bootloader checks before every jump and that the
// host updater writes and checks before it sends a byte. Freestanding; compiled by both.
//
// An image file (head-controller.bin) is the flash content of the application slot:
//
//   offset 0                   header area, kHeaderAreaBytes long: the header record
//                              (kRecordBytes, little-endian, layout below), zero padding
//   offset kHeaderAreaBytes    payload: the application's vector table, code and data,
//                              image_size bytes
//
// The payload starts kHeaderAreaBytes (512) into the slot because the Cortex-M4 vector table
// must be aligned to a power of two at least as large as the table (98 words here).
//
// Record layout (all little-endian):
//    0 u32 magic            kMagic ("VGIM")
//    4 u16 header_version   kHeaderVersion; any other value is refused
//    6 u16 header_bytes     kHeaderAreaBytes (offset of the payload)
//    8 u32 board_id         which board the image is built for (BoardId)
//   12 u32 image_size       payload bytes
//   16 u32 load_address     flash address of the header area (the slot)
//   20 u8  version_major, u8 version_minor, u8 version_patch, u8 reserved (0)
//   24 u32 payload_crc32    CRC-32 (headlink/crc.hpp) of the payload
//   28 u8[32] payload_sha256  SHA-256 (headlink/sha256.hpp) of the payload
//   60 u8[16] name          ASCII, NUL padded (e.g. "head-controller")
//   76 u32 flags            reserved, 0
//   80 u32 header_crc32     CRC-32 of bytes 0..79
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"

namespace headlink::image {

inline constexpr std::uint32_t kMagic = 0x4D49'4756u;  // bytes 'V' 'G' 'I' 'M'
inline constexpr std::uint16_t kHeaderVersion = 1;
inline constexpr std::size_t kHeaderAreaBytes = 512;
inline constexpr std::size_t kRecordBytes = 84;
inline constexpr std::size_t kNameBytes = 16;

/// Boards an image can be built for. The bootloader refuses an image for another board.
enum class BoardId : std::uint32_t {
  stm32f405_head_controller = 1,  ///< the same number as Hello::board_id
};

struct Version {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t patch = 0;
  friend constexpr bool operator==(const Version&, const Version&) = default;
};

struct Header {
  std::uint32_t magic = kMagic;
  std::uint16_t header_version = kHeaderVersion;
  std::uint16_t header_bytes = static_cast<std::uint16_t>(kHeaderAreaBytes);
  std::uint32_t board_id = 0;
  std::uint32_t image_size = 0;
  std::uint32_t load_address = 0;
  Version version{};
  std::uint32_t payload_crc32 = 0;
  std::array<std::uint8_t, Sha256::kDigestBytes> payload_sha256{};
  std::array<char, kNameBytes> name{};
  std::uint32_t flags = 0;
  std::uint32_t header_crc32 = 0;  ///< filled by encode(); checked by decode()
};

/// Why an image was refused. Values are stable: the bootloader reports them over headlink.
enum class Check : std::uint8_t {
  ok = 0,
  truncated,           ///< fewer bytes than a header record or than image_size says
  bad_magic,           ///< no header (an erased or half-written slot)
  bad_header_version,  ///< header_version is not kHeaderVersion
  bad_header_crc,      ///< the record's own CRC does not match
  bad_header_size,     ///< header_bytes is not kHeaderAreaBytes
  wrong_board,         ///< built for another board
  wrong_load_address,  ///< linked for another slot
  bad_size,            ///< image_size is zero, unaligned or larger than the slot
  bad_crc,             ///< payload CRC-32 mismatch
  bad_sha256,          ///< payload SHA-256 mismatch
  bad_vector_table,    ///< initial stack pointer or reset vector outside their regions
};

[[nodiscard]] constexpr std::string_view to_string(Check c) {
  switch (c) {
    case Check::ok:
      return "ok";
    case Check::truncated:
      return "truncated image";
    case Check::bad_magic:
      return "no image header (bad magic)";
    case Check::bad_header_version:
      return "unsupported image header version";
    case Check::bad_header_crc:
      return "image header CRC mismatch";
    case Check::bad_header_size:
      return "unexpected image header size";
    case Check::wrong_board:
      return "image built for another board";
    case Check::wrong_load_address:
      return "image linked for another flash address";
    case Check::bad_size:
      return "image size zero, unaligned or larger than the slot";
    case Check::bad_crc:
      return "image CRC-32 mismatch";
    case Check::bad_sha256:
      return "image SHA-256 mismatch";
    case Check::bad_vector_table:
      return "image vector table points outside flash/RAM";
  }
  return "invalid image check code";
}

namespace detail {
constexpr void put_u16(std::span<std::uint8_t> out, std::size_t at, std::uint16_t v) {
  out[at] = static_cast<std::uint8_t>(v);
  out[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u32(std::span<std::uint8_t> out, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i)
    out[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr std::uint16_t get_u16(std::span<const std::uint8_t> in, std::size_t at) {
  return static_cast<std::uint16_t>(in[at] | (in[at + 1] << 8));
}
constexpr std::uint32_t get_u32(std::span<const std::uint8_t> in, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    v |= std::uint32_t{in[at + i]} << (8 * i);
  return v;
}
}  // namespace detail

/// Writes the record (kRecordBytes) with its header_crc32 computed; returns that CRC.
constexpr std::uint32_t encode(const Header& h, std::span<std::uint8_t, kRecordBytes> out) {
  detail::put_u32(out, 0, h.magic);
  detail::put_u16(out, 4, h.header_version);
  detail::put_u16(out, 6, h.header_bytes);
  detail::put_u32(out, 8, h.board_id);
  detail::put_u32(out, 12, h.image_size);
  detail::put_u32(out, 16, h.load_address);
  out[20] = h.version.major;
  out[21] = h.version.minor;
  out[22] = h.version.patch;
  out[23] = 0;
  detail::put_u32(out, 24, h.payload_crc32);
  for (std::size_t i = 0; i < h.payload_sha256.size(); ++i)
    out[28 + i] = h.payload_sha256[i];
  for (std::size_t i = 0; i < kNameBytes; ++i)
    out[60 + i] = static_cast<std::uint8_t>(h.name[i]);
  detail::put_u32(out, 76, h.flags);
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(out.data(), 80));
  detail::put_u32(out, 80, crc);
  return crc;
}

struct Decoded {
  Check check = Check::truncated;
  Header header{};
};

/// Reads and checks the record itself: length, magic, header version, header CRC, header size.
/// Says nothing about the payload or the board: see check_header() and check_payload().
constexpr Decoded decode(std::span<const std::uint8_t> in) {
  Decoded d;
  if (in.size() < kRecordBytes) return d;
  Header& h = d.header;
  h.magic = detail::get_u32(in, 0);
  h.header_version = detail::get_u16(in, 4);
  h.header_bytes = detail::get_u16(in, 6);
  h.board_id = detail::get_u32(in, 8);
  h.image_size = detail::get_u32(in, 12);
  h.load_address = detail::get_u32(in, 16);
  h.version = Version{in[20], in[21], in[22]};
  h.payload_crc32 = detail::get_u32(in, 24);
  for (std::size_t i = 0; i < h.payload_sha256.size(); ++i)
    h.payload_sha256[i] = in[28 + i];
  for (std::size_t i = 0; i < kNameBytes; ++i)
    h.name[i] = static_cast<char>(in[60 + i]);
  h.flags = detail::get_u32(in, 76);
  h.header_crc32 = detail::get_u32(in, 80);
  if (h.magic != kMagic) {
    d.check = Check::bad_magic;
  } else if (h.header_version != kHeaderVersion) {
    d.check = Check::bad_header_version;
  } else if (crc32(in.first(80)) != h.header_crc32) {
    d.check = Check::bad_header_crc;
  } else if (h.header_bytes != kHeaderAreaBytes) {
    d.check = Check::bad_header_size;
  } else {
    d.check = Check::ok;
  }
  return d;
}

/// Where an image must go: the board it runs on and the slot it is linked for.
struct Slot {
  BoardId board{};
  std::uint32_t address = 0;   ///< flash address of the header area
  std::uint32_t capacity = 0;  ///< bytes in the slot, header area included
};

/// A board as an image must fit it: its application slot and the RAM its stack may use.
struct Target {
  Slot slot{};
  std::uint32_t ram_base = 0;  ///< where the initial stack pointer may point: (base, base+bytes]
  std::uint32_t ram_bytes = 0;
};

/// The boards this release knows. firmware/board/stm32f405's flash_layout.hpp states the same
/// numbers (a static_assert there keeps them equal); the host checks an image against the entry
/// of its board before anything is sent, the bootloader against its own before it writes.
inline constexpr Target kHeadControllerTarget{
    {BoardId::stm32f405_head_controller, 0x0801'0000u, 192u * 1024u}, 0x2000'0000u, 128u * 1024u};

/// The target of a board id, or nullptr for a board this release does not know.
constexpr const Target* target_for(std::uint32_t board_id) {
  if (board_id == static_cast<std::uint32_t>(kHeadControllerTarget.slot.board)) {
    return &kHeadControllerTarget;
  }
  return nullptr;
}

/// Word 0 (initial stack pointer) and word 1 (reset handler) of the payload's vector table.
struct VectorTable {
  std::uint32_t initial_sp = 0;
  std::uint32_t reset_vector = 0;
};

/// Checks a decoded header against the slot: board, address and size.
constexpr Check check_header(const Header& h, const Slot& slot) {
  if (h.board_id != static_cast<std::uint32_t>(slot.board)) return Check::wrong_board;
  if (h.load_address != slot.address) return Check::wrong_load_address;
  if (slot.capacity < kHeaderAreaBytes || h.image_size == 0 || h.image_size % 4 != 0 ||
      h.image_size > slot.capacity - kHeaderAreaBytes) {
    return Check::bad_size;
  }
  return Check::ok;
}

/// Checks the payload bytes (exactly image_size of them) against the header's CRC and SHA-256.
constexpr Check check_payload(const Header& h, std::span<const std::uint8_t> payload) {
  if (payload.size() < h.image_size) return Check::truncated;
  const auto bytes = payload.first(h.image_size);
  if (crc32(bytes) != h.payload_crc32) return Check::bad_crc;
  if (Sha256::digest(bytes) != h.payload_sha256) return Check::bad_sha256;
  return Check::ok;
}

/// Reads the vector table at the start of the payload (zeros if it is shorter than 8 bytes).
constexpr VectorTable vector_table(std::span<const std::uint8_t> payload) {
  if (payload.size() < 8) return {};
  return {detail::get_u32(payload, 0), detail::get_u32(payload, 4)};
}

/// Checks the payload's vector table as the bootloader's jump will use it: the initial stack
/// pointer inside the target's RAM (its top included) and 8-byte aligned, the reset vector a
/// Thumb address (bit 0 set) inside the image's own payload.
constexpr Check check_vector_table(const Header& h, std::span<const std::uint8_t> payload,
                                   const Target& target) {
  if (payload.size() < 8 || h.image_size < 8) return Check::bad_vector_table;
  const VectorTable vt = vector_table(payload);
  const std::uint64_t code_begin = std::uint64_t{target.slot.address} + kHeaderAreaBytes;
  const std::uint64_t code_end = code_begin + h.image_size;
  const std::uint32_t entry = vt.reset_vector & ~1u;
  const bool sp_ok = vt.initial_sp > target.ram_base &&
                     vt.initial_sp - target.ram_base <= target.ram_bytes && vt.initial_sp % 8 == 0;
  const bool pc_ok = (vt.reset_vector & 1u) != 0 && entry >= code_begin && entry < code_end;
  return sp_ok && pc_ok ? Check::ok : Check::bad_vector_table;
}

/// Everything the bootloader checks before it writes a header or jumps, for an image file or a
/// slot's content (header area followed by payload): the record, board, load address, size,
/// CRC-32, SHA-256 and vector table. The host's updater runs the very same function on the file
/// before it erases anything, so nothing it sends can be refused after the erase.
constexpr Decoded check_image(std::span<const std::uint8_t> image, const Target& target) {
  Decoded d = decode(image);
  if (d.check != Check::ok) return d;
  d.check = check_header(d.header, target.slot);
  if (d.check != Check::ok) return d;
  if (image.size() < kHeaderAreaBytes) {
    d.check = Check::truncated;
    return d;
  }
  const auto payload = image.subspan(kHeaderAreaBytes);
  d.check = check_payload(d.header, payload);
  if (d.check != Check::ok) return d;
  d.check = check_vector_table(d.header, payload, target);
  return d;
}

/// The check of header and payload only, without the vector table (no RAM range given).
constexpr Decoded check_image(std::span<const std::uint8_t> image, const Slot& slot) {
  Decoded d = decode(image);
  if (d.check != Check::ok) return d;
  d.check = check_header(d.header, slot);
  if (d.check != Check::ok) return d;
  if (image.size() < kHeaderAreaBytes) {
    d.check = Check::truncated;
    return d;
  }
  d.check = check_payload(d.header, image.subspan(kHeaderAreaBytes));
  return d;
}

/// Fills the header area of `image` (header area followed by the payload) for `slot`: computes
/// image_size, both checksums and the header CRC. The host's stamping tool and the tests use it.
/// Returns Check::ok, or why the image cannot fit the slot.
constexpr Check stamp(std::span<std::uint8_t> image, const Slot& slot, Version version,
                      std::string_view name) {
  if (image.size() <= kHeaderAreaBytes) return Check::truncated;
  const auto payload = image.subspan(kHeaderAreaBytes);
  Header h;
  h.board_id = static_cast<std::uint32_t>(slot.board);
  h.image_size = static_cast<std::uint32_t>(payload.size());
  h.load_address = slot.address;
  h.version = version;
  h.payload_crc32 = crc32(payload);
  h.payload_sha256 = Sha256::digest(payload);
  for (std::size_t i = 0; i < kNameBytes; ++i)
    h.name[i] = i < name.size() ? name[i] : '\0';
  if (payload.size() > 0xFFFF'FFFFu) return Check::bad_size;
  if (const Check c = check_header(h, slot); c != Check::ok) return c;
  for (std::size_t i = 0; i < kHeaderAreaBytes; ++i)
    image[i] = 0;
  encode(h, image.first<kRecordBytes>());
  return Check::ok;
}

}  // namespace headlink::image
