// Interrupt-driven USART with receive and transmit rings, carrying headlink stream frames.
//
// Receive uses backpressure instead of dropping bytes: when the ring is full the handler masks
// RXNEIE and leaves the byte in DR; the main loop unmasks it after it has taken bytes out. In
// QEMU the rest waits in the character device (lossless). On silicon the next byte would overrun
// (counted in overruns()) unless the board wires RTS, which `hardware_flow_control` enables.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "vergence/board/irq.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/ring.hpp"

namespace vergence::board {

struct UsartConfig {
  std::uint32_t baud = 1'000'000;
  bool hardware_flow_control = false;  ///< RTS/CTS (CR3.RTSE/CTSE); needs the pins wired
};

struct UsartCounters {
  std::uint32_t overruns = 0;
  std::uint32_t framing_errors = 0;
  std::uint32_t noise_errors = 0;
  std::uint32_t parity_errors = 0;
  std::uint32_t tx_dropped = 0;  ///< bytes refused by write() because the TX ring was full
};

/// The peripheral is a template parameter so that a Usart object is all zeros and lives in
/// .bss (a member address would put the rings' initial image into flash).
template <std::uintptr_t kBase, std::size_t kRxBytes, std::size_t kTxBytes>
class Usart {
 public:
  /// Its peripheral clock and pins must be on. BRR from the bus clock (RM0090 §30.3.4, OVER8=0).
  void start(std::uint32_t pclk_hz, const UsartConfig& config) {
    using namespace reg::usart_bits;
    auto& u = reg::usart(base_);
    u.CR1 = 0;
    u.BRR = (pclk_hz + config.baud / 2) / config.baud;
    u.CR2 = 0;
    u.CR3 = config.hardware_flow_control ? ((1u << 8) | (1u << 9)) : 0u;
    u.CR1 = kCr1Ue | kCr1Te | kCr1Re | kCr1Rxneie;
  }

  /// Main loop: takes received bytes; re-opens reception after the ring had filled.
  std::size_t read(std::span<std::uint8_t> out) {
    const std::size_t n = rx_.pop(out);
    if (n > 0) {
      const CriticalSection cs;  // CR1 is also modified by the handler
      reg::set_bits(reg::usart(base_).CR1, reg::usart_bits::kCr1Rxneie);
    }
    return n;
  }

  /// Main loop: queues bytes for transmission; returns how many fitted.
  std::size_t write(std::span<const std::uint8_t> bytes) {
    const std::size_t n = tx_.push(bytes);
    counters_.tx_dropped += static_cast<std::uint32_t>(bytes.size() - n);
    if (n > 0) {
      const CriticalSection cs;
      // Fill DR while it is free, then let the TXE interrupt continue. On silicon this moves a
      // byte or two; QEMU's USART sends synchronously, keeps TXE set and raises no TXE
      // interrupt, so there this loop sends everything.
      auto& u = reg::usart(base_);
      std::uint8_t b = 0;
      while ((u.SR & reg::usart_bits::kSrTxe) != 0 && tx_.pop(b))
        u.DR = b;
      if (!tx_.empty()) reg::set_bits(u.CR1, reg::usart_bits::kCr1Txeie);
    }
    return n;
  }

  [[nodiscard]] std::size_t tx_free() const { return tx_.free_space(); }
  [[nodiscard]] bool tx_idle() const {
    return tx_.empty() && (reg::usart(base_).SR & reg::usart_bits::kSrTc) != 0;
  }
  [[nodiscard]] const UsartCounters& counters() const { return counters_; }

  /// The USARTx_IRQHandler body.
  void on_irq() {
    using namespace reg::usart_bits;
    auto& u = reg::usart(base_);
    std::uint32_t sr = u.SR;
    while ((sr & kSrRxne) != 0) {
      count_errors(sr);
      if (rx_.full()) {
        reg::clear_bits(u.CR1, kCr1Rxneie);  // backpressure: leave the byte in DR
        break;
      }
      rx_.push(static_cast<std::uint8_t>(u.DR));  // reading DR clears RXNE and the error flags
      sr = u.SR;
    }
    if ((sr & kSrOre) != 0 && (sr & kSrRxne) == 0) {
      ++counters_.overruns;
      (void)u.DR;  // SR then DR clears ORE
    }
    if ((u.CR1 & kCr1Txeie) != 0) {
      while ((u.SR & kSrTxe) != 0) {
        std::uint8_t b = 0;
        if (!tx_.pop(b)) {
          reg::clear_bits(u.CR1, kCr1Txeie);
          break;
        }
        u.DR = b;
      }
    }
  }

 private:
  void count_errors(std::uint32_t sr) {
    using namespace reg::usart_bits;
    if ((sr & kSrOre) != 0) ++counters_.overruns;
    if ((sr & kSrFe) != 0) ++counters_.framing_errors;
    if ((sr & kSrNf) != 0) ++counters_.noise_errors;
    if ((sr & kSrPe) != 0) ++counters_.parity_errors;
  }

  static constexpr std::uintptr_t base_ = kBase;
  ByteRing<kRxBytes> rx_;
  ByteRing<kTxBytes> tx_;
  UsartCounters counters_;
};

}  // namespace vergence::board
