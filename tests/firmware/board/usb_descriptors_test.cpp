#include "vergence/board/usb_descriptors.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using namespace vergence::board::usb;

TEST(UsbDescriptors, DeviceDescriptor) {
  const auto d = device_descriptor(1, 2, 3);
  EXPECT_EQ(d[0], 18);
  EXPECT_EQ(d[1], 1);
  EXPECT_EQ(d[2] | (d[3] << 8), 0x0200);  // USB 2.0
  EXPECT_EQ(d[7], 64);
  EXPECT_EQ(d[8] | (d[9] << 8), kVendorId);
  EXPECT_EQ(d[10] | (d[11] << 8), kProductId);
  EXPECT_EQ(d[12], 0x23);  // bcdDevice 1.2.3 -> 0x0123
  EXPECT_EQ(d[13], 0x01);
  EXPECT_EQ(d[14], kManufacturerIndex);
  EXPECT_EQ(d[15], kProductIndex);
  EXPECT_EQ(d[16], kSerialIndex);
  EXPECT_EQ(d[17], 1);
}

TEST(UsbDescriptors, ConfigurationHasOneVendorInterfaceWithTwoBulkEndpoints) {
  const auto c = configuration_descriptor();
  EXPECT_EQ(c[2] | (c[3] << 8), static_cast<int>(c.size()));  // wTotalLength
  EXPECT_EQ(c[4], 1);                                         // one interface
  // Walk the descriptors.
  std::size_t at = 0;
  int interfaces = 0, bulk_in = 0, bulk_out = 0;
  while (at < c.size()) {
    const std::uint8_t len = c[at], type = c[at + 1];
    ASSERT_GT(len, 0);
    if (type == 4) {
      ++interfaces;
      EXPECT_EQ(c[at + 4], 2);     // endpoints
      EXPECT_EQ(c[at + 5], 0xFF);  // vendor class
      EXPECT_EQ(c[at + 8], kInterfaceIndex);
    }
    if (type == 5) {
      EXPECT_EQ(c[at + 3], 0x02);  // bulk
      EXPECT_EQ(c[at + 4] | (c[at + 5] << 8), 64);
      if (c[at + 2] == kBulkInEp) ++bulk_in;
      if (c[at + 2] == kBulkOutEp) ++bulk_out;
    }
    at += len;
  }
  EXPECT_EQ(at, c.size());
  EXPECT_EQ(interfaces, 1);
  EXPECT_EQ(bulk_in, 1);
  EXPECT_EQ(bulk_out, 1);
}

TEST(UsbDescriptors, SerialNumberFromUniqueId) {
  const std::uint32_t uid[3] = {0x0012'3456u, 0x89AB'CDEFu, 0xFEDC'BA98u};
  const auto s = serial_number(uid);
  EXPECT_EQ(std::string(s.data(), s.size()), "0012345689ABCDEFFEDCBA98");
  std::array<std::uint8_t, 64> buf{};
  const std::size_t n = string_descriptor(std::string_view(s.data(), s.size()), buf);
  ASSERT_EQ(n, 2u + 2u * 24u);
  EXPECT_EQ(buf[0], n);
  EXPECT_EQ(buf[1], 3);
  EXPECT_EQ(buf[2], '0');
  EXPECT_EQ(buf[3], 0);
  EXPECT_EQ(buf[2 + 2 * 23], '8');
}

TEST(UsbDescriptors, StringsFitOnePacketAndOverlongOnesAreRefused) {
  std::array<std::uint8_t, 64> buf{};
  EXPECT_EQ(string_descriptor(kProduct, buf), 2 + 2 * kProduct.size());
  EXPECT_EQ(string_descriptor(std::string(40, 'x'), buf), 0u);  // 82 bytes > one packet
  std::array<std::uint8_t, 4> small{};
  EXPECT_EQ(string_descriptor("abc", small), 0u);
}

TEST(UsbDescriptors, SetupPacketParsing) {
  const std::array<std::uint8_t, 8> raw{0x80, 6, 0x03, 0x02, 0x09, 0x04, 0xFF, 0x00};
  const auto s = parse_setup(raw);
  EXPECT_EQ(s.request_type, 0x80);
  EXPECT_EQ(s.request, 6);
  EXPECT_EQ(s.value, 0x0203);
  EXPECT_EQ(s.index, 0x0409);
  EXPECT_EQ(s.length, 255);
}

}  // namespace
