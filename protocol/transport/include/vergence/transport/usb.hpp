// USB through libusb: the head controller's vendor-specific interface (class 0xFF) with one bulk
// OUT and one bulk IN endpoint, used as a byte stream. Devices are selected by VID:PID and,
// optionally, serial number. When the device is unplugged, calls return IoStatus::disconnected
// and the transport looks for it again (on libusb hotplug events where the platform has them,
// by rescanning otherwise); when it is back, it is reopened and a `reconnected` event is queued.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/transport/error.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

// The pid.codes test VID/PID pair Vergence head controllers enumerate with.
inline constexpr std::uint16_t kHeadUsbVendorId = 0x1209;
inline constexpr std::uint16_t kHeadUsbProductId = 0x0001;

struct UsbSelector {
  std::uint16_t vendor_id = kHeadUsbVendorId;
  std::uint16_t product_id = kHeadUsbProductId;
  std::string serial;  // empty: any
};
// Parses "VID:PID" or "VID:PID:SERIAL" (hexadecimal ids, e.g. "1209:0001:HC0042"); an empty
// string gives the default selector. Throws LinkError naming what was wrong.
UsbSelector parse_usb_selector(const std::string& text);
std::string to_string(const UsbSelector& selector);

struct UsbDeviceInfo {
  std::uint8_t bus = 0;
  std::uint8_t address = 0;
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string serial;
  std::string product;
};
// Devices on the system that match the selector's VID:PID (and serial, if given).
std::vector<UsbDeviceInfo> list_usb_devices(const UsbSelector& selector);

struct UsbOptions {
  // Shortest interval between two rescans for an unplugged device when libusb has no hotplug.
  Duration rescan_interval = std::chrono::milliseconds{250};
};

class UsbTransport final : public StreamTransport {
 public:
  // Opens the first device that matches. Throws LinkBusyError naming the program that has claimed
  // its vendor interface (pid 0 when that is not visible), LinkError if no device matches (the
  // message lists what was found instead) or the interface cannot be claimed for another reason.
  static std::unique_ptr<UsbTransport> open(const UsbSelector& selector, UsbOptions options = {});
  ~UsbTransport() override;

  std::string name() const override;
  IoResult write(std::span<const std::uint8_t> bytes, Duration timeout) override;
  IoResult read(std::span<std::uint8_t> buffer, Duration timeout) override;
  bool connected() const;
  bool hotplug_supported() const;

 private:
  struct Impl;
  explicit UsbTransport(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::transport
