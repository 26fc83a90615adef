// The device side of the USB link through Linux FunctionFS: a vendor-specific interface with one
// bulk OUT and one bulk IN endpoint (what the head controller's USB device has), served from user
// space on a gadget (a real UDC, or dummy_hcd in the VM tests). The emulator uses it to appear on
// USB as a head controller; UsbTransport is the host side.
//
// The gadget itself (VID:PID, strings, configuration, binding to a UDC) is configured through
// configfs by the caller; open() writes the function's descriptors to <mount>/ep0, after which
// the gadget may be bound. I/O uses Linux AIO on the endpoint files so that every call honours
// its timeout; transfers start only once the host has configured the function (ENABLE on ep0).
#pragma once

#include <memory>
#include <string>

#include "vergence/transport/error.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

struct FunctionFsOptions {
  std::string interface_name = "Vergence headlink";
  std::size_t max_pending_write_bytes = 256 * 1024;  // accepted but not yet sent to the host
};

class FunctionFsDevice final : public StreamTransport {
 public:
  // `mount_dir` is where the function's functionfs instance is mounted (it holds ep0). Throws
  // LinkError if the descriptors are refused or the endpoint files do not appear.
  static std::unique_ptr<FunctionFsDevice> open(const std::string& mount_dir,
                                                const FunctionFsOptions& options = {});
  ~FunctionFsDevice() override;

  std::string name() const override;
  // Bytes are queued and sent as the host reads them; ok means all were accepted. Returns
  // disconnected if the host has not configured the function within the timeout.
  IoResult write(std::span<const std::uint8_t> bytes, Duration timeout) override;
  IoResult read(std::span<std::uint8_t> buffer, Duration timeout) override;
  // True while the host has the function configured (between ENABLE and DISABLE/UNBIND).
  bool enabled();

 private:
  struct Impl;
  explicit FunctionFsDevice(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::transport
