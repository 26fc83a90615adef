// Runs inside the test VM (cases/t_usb.sh): UsbTransport (libusb) against a FunctionFsDevice
// echo gadget on dummy_hcd, including unplug (unbinding the gadget) and reconnection.
//   VERGENCE_VM_USB       VID:PID:SERIAL of the gadget
//   VERGENCE_VM_USB_UDC   the gadget's configfs UDC file; VERGENCE_VM_UDC the UDC's name
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "vergence/transport/usb.hpp"

namespace vergence::transport {
namespace {

using namespace std::chrono_literals;

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

// Writes all of `tx` and reads until as many bytes came back.
std::vector<std::uint8_t> echo(UsbTransport& usb, const std::vector<std::uint8_t>& tx) {
  const auto w = usb.write(tx, 2s);
  EXPECT_EQ(w.status, IoStatus::ok) << usb.last_error();
  EXPECT_EQ(w.bytes, tx.size());
  std::vector<std::uint8_t> rx;
  std::vector<std::uint8_t> buffer(4096);
  const Deadline deadline{5s};
  while (rx.size() < tx.size() && !deadline.expired()) {
    const auto r = usb.read(buffer, deadline.remaining());
    if (r.status != IoStatus::ok) break;
    rx.insert(rx.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  return rx;
}

std::vector<std::uint8_t> pattern(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<std::uint8_t>(i * 31 + n);
  return v;
}

void bind_gadget(bool bound) {
  std::ofstream udc{env("VERGENCE_VM_USB_UDC")};
  udc << (bound ? env("VERGENCE_VM_UDC") : std::string{}) << "\n";
}

TEST(VmUsb, ListFindsTheGadgetBySerial) {
  const auto selector = parse_usb_selector(env("VERGENCE_VM_USB"));
  const auto found = list_usb_devices(selector);
  ASSERT_EQ(found.size(), 1U);
  EXPECT_EQ(found[0].serial, selector.serial);
  EXPECT_EQ(found[0].product, "Vergence VM gadget");
}

TEST(VmUsb, WrongSerialNamesTheSerialsPresent) {
  auto selector = parse_usb_selector(env("VERGENCE_VM_USB"));
  const std::string real = selector.serial;
  selector.serial = "NOPE";
  try {
    UsbTransport::open(selector);
    FAIL() << "opened a device with the wrong serial";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string{e.what()}.find("'" + real + "'"), std::string::npos) << e.what();
  }
}

TEST(VmUsb, BulkEchoOfManySizes) {
  auto usb = UsbTransport::open(parse_usb_selector(env("VERGENCE_VM_USB")));
  ASSERT_TRUE(usb->connected());
  // 512 and 1024 are whole high-speed packets: they need the zero-length packet to complete.
  for (std::size_t n : {1U, 5U, 63U, 64U, 511U, 512U, 1000U, 1024U, 16383U, 16384U, 40000U}) {
    const auto tx = pattern(n);
    EXPECT_EQ(echo(*usb, tx), tx) << n << " bytes";
  }
  std::vector<std::uint8_t> buffer(64);
  EXPECT_EQ(usb->read(buffer, 50ms).status, IoStatus::timeout);
}

TEST(VmUsb, UnplugIsReportedAndTheDeviceIsReopened) {
  auto usb = UsbTransport::open(parse_usb_selector(env("VERGENCE_VM_USB")));
  EXPECT_EQ(echo(*usb, pattern(100)), pattern(100));
  bind_gadget(false);
  std::vector<std::uint8_t> buffer(64);
  IoStatus status = IoStatus::ok;
  for (int i = 0; i < 50 && status != IoStatus::disconnected; ++i)
    status = usb->read(buffer, 100ms).status;
  ASSERT_EQ(status, IoStatus::disconnected);
  EXPECT_FALSE(usb->connected());
  EXPECT_EQ(usb->stats().disconnects, 1U);
  bind_gadget(true);
  // The transport looks for the device again on the next calls.
  for (int i = 0; i < 100 && !usb->connected(); ++i)
    usb->read(buffer, 100ms);
  ASSERT_TRUE(usb->connected());
  EXPECT_EQ(usb->stats().reconnects, 1U);
  EXPECT_EQ(echo(*usb, pattern(3000)), pattern(3000));
  bool saw_disconnect = false;
  bool saw_reconnect = false;
  for (const auto& e : usb->take_events()) {
    saw_disconnect |= e.kind == LinkEvent::Kind::disconnected;
    saw_reconnect |= e.kind == LinkEvent::Kind::reconnected;
  }
  EXPECT_TRUE(saw_disconnect);
  EXPECT_TRUE(saw_reconnect);
}

}  // namespace
}  // namespace vergence::transport
