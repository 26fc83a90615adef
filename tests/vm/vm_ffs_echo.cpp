// The device side of the VM's USB test: a FunctionFsDevice that echoes every byte it receives.
// usage: vm_ffs_echo MOUNT_DIR    (functionfs mounted there; the gadget is bound afterwards)
// It prints "ready" once its descriptors are written and runs until killed.
#include <csignal>
#include <cstdio>
#include <vector>

#include "vergence/transport/functionfs.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vm_ffs_echo MOUNT_DIR\n");
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    auto device = vergence::transport::FunctionFsDevice::open(argv[1]);
    std::printf("ready\n");
    std::fflush(stdout);
    std::vector<std::uint8_t> buffer(65536);
    while (g_stop == 0) {
      const auto got = device->read(buffer, std::chrono::milliseconds{200});
      if (got.status != vergence::transport::IoStatus::ok) continue;
      device->write({buffer.data(), got.bytes}, std::chrono::seconds{5});
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vm_ffs_echo: %s\n", e.what());
    return 1;
  }
  return 0;
}
