// bxCAN1 driver: classic CAN at 1 Mbit/s by default, hardware acceptance filters, a software
// transmit queue in front of the three mailboxes (sent in order: TXFP), a receive queue filled
// from FIFO 0, automatic bus-off recovery (ABOM) and the error counters for status reports.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "vergence/board/can_config.hpp"

namespace vergence::board {

struct CanFrame {
  std::uint32_t id = 0;   ///< 11 or 29 bits
  bool extended = false;  ///< headlink uses 29-bit identifiers
  std::uint8_t dlc = 0;   ///< 0..8
  std::array<std::uint8_t, 8> data{};
};

struct CanConfig {
  std::uint32_t bitrate = 1'000'000;
  std::uint32_t sample_point_permille = 875;
  /// Polls of INAK before giving up (leaving init needs 11 recessive bits on the bus).
  std::uint32_t ready_polls = 200'000;
  bool loopback = false;  ///< self test: frames go to our own receiver, not the bus
};

struct CanStatus {
  bool running = false;        ///< left initialisation mode
  bool bus_off = false;        ///< ESR.BOFF now (ABOM recovers after 128 x 11 recessive bits)
  bool error_passive = false;  ///< ESR.EPVF
  bool error_warning = false;  ///< ESR.EWGF
  std::uint8_t tx_error_count = 0;
  std::uint8_t rx_error_count = 0;
  std::uint8_t last_error_code = 0;  ///< ESR.LEC (0 none, 1 stuff, 2 form, 3 ack, ...)
  std::uint32_t bus_off_events = 0;
  std::uint32_t rx_fifo_overruns = 0;
  std::uint32_t rx_queue_drops = 0;
  std::uint32_t tx_queue_drops = 0;
  std::uint32_t tx_frames = 0;
  std::uint32_t rx_frames = 0;
};

class BxCan {
 public:
  static constexpr std::size_t kTxQueue = 32;
  static constexpr std::size_t kRxQueue = 32;

  /// Pins and clock must be configured. Returns false if the bit timing has no exact solution
  /// or the controller did not enter/leave initialisation mode (no transceiver, no bus, or an
  /// emulator without bxCAN); status() tells which.
  bool start(std::uint32_t pclk_hz, const CanConfig& config, std::span<const CanFilter> filters);

  /// Queues a frame; false (counted) when the queue is full.
  bool send(const CanFrame& frame);
  [[nodiscard]] std::size_t tx_free() const { return kTxQueue - (tx_head_ - tx_tail_); }
  /// Takes the oldest received frame.
  bool receive(CanFrame& frame);

  [[nodiscard]] CanStatus status() const;

  /// Main loop: counts bus-off events and restarts transmission after a recovery.
  void poll();

  // Interrupt handler bodies.
  void on_tx_irq();
  void on_rx0_irq();

 private:
  void fill_mailboxes();

  std::array<CanFrame, kTxQueue> tx_{};
  volatile std::uint32_t tx_head_ = 0;  // written by send() (main)
  volatile std::uint32_t tx_tail_ = 0;  // written by fill_mailboxes() (TX interrupt or main)
  std::array<CanFrame, kRxQueue> rx_{};
  volatile std::uint32_t rx_head_ = 0;  // RX interrupt
  volatile std::uint32_t rx_tail_ = 0;  // main
  bool running_ = false;
  bool was_bus_off_ = false;
  std::uint32_t bus_off_events_ = 0;
  std::uint32_t rx_fifo_overruns_ = 0;
  std::uint32_t rx_queue_drops_ = 0;
  std::uint32_t tx_queue_drops_ = 0;
  std::uint32_t tx_frames_ = 0;
  std::uint32_t rx_frames_ = 0;
};

}  // namespace vergence::board
