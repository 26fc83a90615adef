// USB descriptors of the head controller (USB 2.0 §9.6), built at start-up from the identity
// and the chip's unique id. Register-free, so they are checked on the host.
//
// One configuration, one vendor-class interface (class 0xFF) with a bulk OUT endpoint 0x01 and
// a bulk IN endpoint 0x81, 64-byte packets, carrying the headlink stream framing both ways.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace vergence::board::usb {

/// pid.codes' test VID/PID (0x1209:0x0001). A production run needs its own allocation; the
/// host matches the strings as well, so a changed PID only needs the host's table updated.
inline constexpr std::uint16_t kVendorId = 0x1209;
inline constexpr std::uint16_t kProductId = 0x0001;
inline constexpr std::string_view kManufacturer = "Vergence";
inline constexpr std::string_view kProduct = "Vergence head controller";
inline constexpr std::string_view kInterfaceName = "headlink";
inline constexpr std::uint8_t kBulkOutEp = 0x01;
inline constexpr std::uint8_t kBulkInEp = 0x81;
inline constexpr std::uint16_t kMaxPacket = 64;
inline constexpr std::size_t kSerialChars = 24;  ///< 96-bit unique id as hex

// String descriptor indices (USB 2.0 §9.6.7): constants, like the endpoint addresses above.
inline constexpr std::uint8_t kLangIds = 0;
inline constexpr std::uint8_t kManufacturerIndex = 1;
inline constexpr std::uint8_t kProductIndex = 2;
inline constexpr std::uint8_t kSerialIndex = 3;
inline constexpr std::uint8_t kInterfaceIndex = 4;

/// Device descriptor (18 bytes). bcdDevice carries the firmware version as 0xMMmp
/// (major, minor << 4 | patch, each nibble saturated).
constexpr std::array<std::uint8_t, 18> device_descriptor(std::uint8_t major, std::uint8_t minor,
                                                         std::uint8_t patch) {
  const std::uint8_t lo =
      static_cast<std::uint8_t>(((minor > 15 ? 15 : minor) << 4) | (patch > 15 ? 15 : patch));
  return {18,
          0x01,  // bLength, DEVICE
          0x00,
          0x02,  // bcdUSB 2.00
          0x00,
          0x00,
          0x00,        // class in the interface
          kMaxPacket,  // bMaxPacketSize0
          kVendorId & 0xFF,
          kVendorId >> 8,
          kProductId & 0xFF,
          kProductId >> 8,
          lo,
          major,  // bcdDevice
          kManufacturerIndex,
          kProductIndex,
          kSerialIndex,
          1};  // bNumConfigurations
}

/// Configuration descriptor with its interface and both endpoints (32 bytes).
constexpr std::array<std::uint8_t, 32> configuration_descriptor() {
  return {
      9, 0x02, 32,         0,    1,          1,    0,    0x80, 50,  // config: bus powered, 100 mA
      9, 0x04, 0,          0,    2,          0xFF, 0x00, 0x00, kInterfaceIndex,  // vendor interface
      7, 0x05, kBulkOutEp, 0x02, kMaxPacket, 0,    0,                            // bulk OUT
      7, 0x05, kBulkInEp,  0x02, kMaxPacket, 0,    0};                           // bulk IN
}

/// The unique id as 24 upper-case hex digits, word 0 first, most significant nibble first.
constexpr std::array<char, kSerialChars> serial_number(const std::uint32_t (&uid)[3]) {
  constexpr std::string_view kHex = "0123456789ABCDEF";
  std::array<char, kSerialChars> out{};
  for (std::size_t w = 0; w < 3; ++w) {
    for (std::size_t n = 0; n < 8; ++n) {
      out[8 * w + n] = kHex[(uid[w] >> (28 - 4 * n)) & 0xFu];
    }
  }
  return out;
}

/// A string descriptor (UTF-16LE of an ASCII string) written into `out`; returns its length,
/// or 0 if it does not fit (`out` must hold 2 + 2 * text.size() bytes, at most 64).
constexpr std::size_t string_descriptor(std::string_view text, std::span<std::uint8_t> out) {
  const std::size_t length = 2 + 2 * text.size();
  if (length > out.size() || length > kMaxPacket) return 0;
  out[0] = static_cast<std::uint8_t>(length);
  out[1] = 0x03;
  for (std::size_t i = 0; i < text.size(); ++i) {
    out[2 + 2 * i] = static_cast<std::uint8_t>(text[i] & 0x7F);
    out[3 + 2 * i] = 0;
  }
  return length;
}

/// String descriptor 0: the supported languages (English, United States).
inline constexpr std::array<std::uint8_t, 4> kLanguageDescriptor{4, 0x03, 0x09, 0x04};

/// A SETUP packet (USB 2.0 §9.3).
struct SetupPacket {
  std::uint8_t request_type = 0;
  std::uint8_t request = 0;
  std::uint16_t value = 0;
  std::uint16_t index = 0;
  std::uint16_t length = 0;
};

constexpr SetupPacket parse_setup(std::span<const std::uint8_t, 8> b) {
  return {b[0], b[1], static_cast<std::uint16_t>(b[2] | (b[3] << 8)),
          static_cast<std::uint16_t>(b[4] | (b[5] << 8)),
          static_cast<std::uint16_t>(b[6] | (b[7] << 8))};
}

}  // namespace vergence::board::usb
