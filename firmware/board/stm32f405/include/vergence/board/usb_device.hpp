// USB OTG FS in device mode (RM0090 §34): enumeration on endpoint 0 and the vendor interface's
// bulk pipe (EP1 OUT and EP1 IN, 64-byte packets) as a byte stream with rings on both sides.
//
// Flow control is USB's own: the OUT endpoint is re-armed only when the receive ring has room
// for a whole packet, so the host is NAKed rather than data dropped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "vergence/board/ring.hpp"
#include "vergence/board/usb_descriptors.hpp"

namespace vergence::board {

struct UsbCounters {
  std::uint32_t resets = 0;
  std::uint32_t setups = 0;
  std::uint32_t stalls = 0;  ///< requests we do not support (answered with STALL)
  std::uint32_t tx_dropped = 0;
};

class UsbDevice {
 public:
  /// Clocks, pins and core. Needs the 48 MHz clock (ClockStatus::usb_clock_ok()).
  /// Returns false when the core did not come out of reset (bounded waits).
  bool start(std::uint8_t fw_major, std::uint8_t fw_minor, std::uint8_t fw_patch,
             const std::uint32_t (&unique_id)[3]);

  std::size_t read(std::span<std::uint8_t> out);
  std::size_t write(std::span<const std::uint8_t> bytes);
  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] std::size_t tx_free() const { return tx_.free_space(); }
  [[nodiscard]] const UsbCounters& counters() const { return counters_; }

  void on_irq();

 private:
  void on_reset();
  void on_rx_fifo();
  void on_setup();
  void ep0_send(std::span<const std::uint8_t> data);
  void ep0_stall();
  void configure_bulk(bool on);
  void arm_bulk_out();
  void kick_bulk_in();

  ByteRing<512> rx_;
  ByteRing<1024> tx_;
  std::array<std::uint8_t, 18> device_desc_{};
  std::array<std::uint8_t, 2 + 2 * usb::kSerialChars> serial_desc_{};
  std::array<std::uint8_t, 8> setup_{};
  std::array<std::uint8_t, 64> scratch_{};
  volatile bool configured_ = false;
  volatile bool out_armed_ = false;
  volatile bool in_busy_ = false;
  bool last_in_full_ = false;
  std::uint8_t configuration_ = 0;
  UsbCounters counters_;
};

}  // namespace vergence::board
