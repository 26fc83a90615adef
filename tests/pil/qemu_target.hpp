// Runs a firmware image in qemu-system-arm -M netduinoplus2 with USART1 (the headlink stream)
// and USART2 (the plant channel) on Unix sockets, deterministic under -icount shift=0,sleep=off.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vergence::pil {

struct QemuOptions {
  std::string kernel_elf;  ///< loaded with -kernel (the bootloader)
  std::string app_bin;     ///< raw image loaded at app_address (may be empty)
  std::uint32_t app_address = 0x0801'0000;
  std::string plugin;    ///< -plugin argument (may be empty)
  std::string work_dir;  ///< sockets and logs
};

class QemuTarget {
 public:
  explicit QemuTarget(QemuOptions options);
  ~QemuTarget();
  QemuTarget(const QemuTarget&) = delete;
  QemuTarget& operator=(const QemuTarget&) = delete;

  /// Starts QEMU and connects both sockets. Returns an error text, empty on success.
  std::string start();
  /// Sends SIGTERM to QEMU (by its pid) and waits for it; the plugin writes its counts at exit.
  void stop();

  bool send_host(std::span<const std::uint8_t> bytes);
  /// Whatever arrived on the host socket within `wait` (possibly nothing).
  std::vector<std::uint8_t> receive_host(std::chrono::milliseconds wait);
  bool send_plant(std::span<const std::uint8_t> bytes);
  /// Exactly `n` bytes from the plant socket, or fewer if `wait` ran out.
  std::vector<std::uint8_t> receive_plant(std::size_t n, std::chrono::milliseconds wait);

  [[nodiscard]] std::string log_path() const { return options_.work_dir + "/qemu.log"; }

 private:
  QemuOptions options_;
  pid_t pid_ = -1;
  int host_fd_ = -1;
  int plant_fd_ = -1;
};

}  // namespace vergence::pil
