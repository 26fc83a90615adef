// Host-side tests of the USB transport's selector parsing; the transport is tested against a
// FunctionFS gadget in the VM (tests/vm/vm_usb_test.cpp).
#include "vergence/transport/usb.hpp"

#include <gtest/gtest.h>

namespace vergence::transport {
namespace {

TEST(UsbSelectorParse, DefaultsAndForms) {
  const auto d = parse_usb_selector("");
  EXPECT_EQ(d.vendor_id, kHeadUsbVendorId);
  EXPECT_EQ(d.product_id, kHeadUsbProductId);
  EXPECT_TRUE(d.serial.empty());
  const auto s = parse_usb_selector("1d6b:0104");
  EXPECT_EQ(s.vendor_id, 0x1d6b);
  EXPECT_EQ(s.product_id, 0x0104);
  const auto t = parse_usb_selector("1209:00ff:HC:0042");
  EXPECT_EQ(t.product_id, 0x00ff);
  EXPECT_EQ(t.serial, "HC:0042");  // everything after the second colon
  EXPECT_EQ(to_string(t), "1209:00ff:HC:0042");
  EXPECT_EQ(to_string(s), "1d6b:0104");
}

TEST(UsbSelectorParse, ErrorsSayWhatWasWrong) {
  const auto message = [](const std::string& text) {
    try {
      parse_usb_selector(text);
    } catch (const LinkError& e) {
      return std::string{e.what()};
    }
    return std::string{"(accepted)"};
  };
  EXPECT_NE(message("1209").find("expected VID:PID"), std::string::npos);
  EXPECT_NE(message("12g9:0001").find("vendor id '12g9'"), std::string::npos);
  EXPECT_NE(message("1209:12345").find("product id '12345'"), std::string::npos);
  EXPECT_NE(message("1209:").find("product id ''"), std::string::npos);
  EXPECT_NE(message("1209:0001:").find("empty serial"), std::string::npos);
}

TEST(UsbOpen, AbsentDeviceIsAClearError) {
  try {
    UsbTransport::open(parse_usb_selector("0000:0000"));
    FAIL();
  } catch (const LinkError& e) {
    const std::string text = e.what();
    EXPECT_TRUE(text.find("no USB device 0000:0000") != std::string::npos ||
                text.find("libusb_init") != std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace vergence::transport
