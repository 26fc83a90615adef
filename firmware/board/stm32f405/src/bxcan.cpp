#include "vergence/board/bxcan.hpp"

#include "vergence/board/irq.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board {
namespace {

using namespace reg::can_bits;

bool poll_until(std::uint32_t polls, bool (*done)()) {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if (done()) return true;
  }
  return false;
}

}  // namespace

bool BxCan::start(std::uint32_t pclk_hz, const CanConfig& config,
                  std::span<const CanFilter> filters) {
  auto& can = reg::can1();
  running_ = false;
  const auto timing = solve_can_timing(pclk_hz, config.bitrate, config.sample_point_permille);
  if (!timing) return false;

  reg::clear_bits(can.MCR, kMcrSleep);
  reg::set_bits(can.MCR, kMcrInrq);
  if (!poll_until(config.ready_polls, [] { return (reg::can1().MSR & kMsrInak) != 0; }))
    return false;

  // Automatic bus-off recovery, automatic retransmission, FIFO order for the mailboxes,
  // FIFO overwrite off (a full FIFO refuses new frames and counts FOVR), frozen in debug.
  can.MCR = kMcrInrq | kMcrAbom | kMcrTxfp | kMcrDbf;
  can.BTR = timing->btr() | (config.loopback ? (1u << 30) : 0u);

  // Acceptance filters: banks 0..13 belong to CAN1 (CAN2SB = 14).
  reg::set_bits(can.FMR, kFmrFinit);
  reg::modify(can.FMR, 0x3Fu << 8, 14u << 8);
  can.FA1R = 0;
  std::uint32_t bank = 0;
  for (const CanFilter& f : filters) {
    if (bank >= 14) break;
    const auto words = filter_words(f);
    const std::uint32_t bit = 1u << bank;
    reg::clear_bits(can.FM1R, bit);  // mask mode
    reg::set_bits(can.FS1R, bit);    // 32-bit scale
    if (f.fifo == 1) {
      reg::set_bits(can.FFA1R, bit);
    } else {
      reg::clear_bits(can.FFA1R, bit);
    }
    can.FB[bank].FR1 = words.fr1;
    can.FB[bank].FR2 = words.fr2;
    reg::set_bits(can.FA1R, bit);
    ++bank;
  }
  reg::clear_bits(can.FMR, kFmrFinit);

  can.IER = kIerTmeie | kIerFmpie0 | kIerFovie0;
  reg::clear_bits(can.MCR, kMcrInrq);
  if (!poll_until(config.ready_polls, [] { return (reg::can1().MSR & kMsrInak) == 0; }))
    return false;
  running_ = true;
  irq_enable(Irq::can1_tx, priority::kCan);
  irq_enable(Irq::can1_rx0, priority::kCan);
  return true;
}

bool BxCan::send(const CanFrame& frame) {
  {
    const std::uint32_t head = tx_head_;
    if (head - tx_tail_ >= kTxQueue) {
      ++tx_queue_drops_;
      return false;
    }
    tx_[head % kTxQueue] = frame;
    tx_head_ = head + 1;
  }
  if (!running_) return true;
  const CriticalSection cs;  // the TX interrupt also fills mailboxes
  fill_mailboxes();
  return true;
}

void BxCan::fill_mailboxes() {
  auto& can = reg::can1();
  while (tx_tail_ != tx_head_) {
    const std::uint32_t tsr = can.TSR;
    const std::uint32_t free_box = (tsr >> 26) & 0x7u;  // TME0..TME2
    if (free_box == 0) return;
    const std::uint32_t box = (free_box & 1u) != 0 ? 0u : ((free_box & 2u) != 0 ? 1u : 2u);
    const CanFrame& f = tx_[tx_tail_ % kTxQueue];
    auto& mb = can.TX[box];
    mb.TIR = f.extended ? (((f.id & 0x1FFF'FFFFu) << 3) | kIrIde) : ((f.id & 0x7FFu) << 21);
    mb.TDTR = f.dlc > 8 ? 8u : f.dlc;
    mb.TDLR = std::uint32_t{f.data[0]} | (std::uint32_t{f.data[1]} << 8) |
              (std::uint32_t{f.data[2]} << 16) | (std::uint32_t{f.data[3]} << 24);
    mb.TDHR = std::uint32_t{f.data[4]} | (std::uint32_t{f.data[5]} << 8) |
              (std::uint32_t{f.data[6]} << 16) | (std::uint32_t{f.data[7]} << 24);
    reg::set_bits(mb.TIR, kIrTxrq);
    tx_tail_ = tx_tail_ + 1;
  }
}

bool BxCan::receive(CanFrame& frame) {
  const std::uint32_t tail = rx_tail_;
  if (rx_head_ == tail) return false;
  frame = rx_[tail % kRxQueue];
  rx_tail_ = tail + 1;
  return true;
}

void BxCan::on_tx_irq() {
  auto& can = reg::can1();
  const std::uint32_t tsr = can.TSR;
  for (std::uint32_t box = 0; box < 3; ++box) {
    const std::uint32_t rqcp = kTsrRqcp0 << (8 * box);
    if ((tsr & rqcp) != 0) {
      if ((tsr & (2u << (8 * box))) != 0) ++tx_frames_;  // TXOKx
      can.TSR = rqcp;                                    // rc_w1, also clears TXOK/ALST/TERR
    }
  }
  fill_mailboxes();
}

void BxCan::on_rx0_irq() {
  auto& can = reg::can1();
  if ((can.RF0R & kRfFovr) != 0) {
    ++rx_fifo_overruns_;
    can.RF0R = kRfFovr;
  }
  while ((can.RF0R & kRfFmpMask) != 0) {
    const auto& mb = can.RX[0];
    const std::uint32_t rir = mb.RIR;
    CanFrame f;
    f.extended = (rir & kIrIde) != 0;
    f.id = f.extended ? (rir >> 3) & 0x1FFF'FFFFu : (rir >> 21) & 0x7FFu;
    f.dlc = static_cast<std::uint8_t>(mb.RDTR & 0xFu);
    if (f.dlc > 8) f.dlc = 8;
    const std::uint32_t lo = mb.RDLR, hi = mb.RDHR;
    for (std::size_t i = 0; i < 4; ++i) {
      f.data[i] = static_cast<std::uint8_t>(lo >> (8 * i));
      f.data[4 + i] = static_cast<std::uint8_t>(hi >> (8 * i));
    }
    reg::set_bits(can.RF0R, kRfRfom);   // release the FIFO slot
    if ((rir & kIrRtr) != 0) continue;  // headlink uses no remote frames
    const std::uint32_t head = rx_head_;
    if (head - rx_tail_ >= kRxQueue) {
      ++rx_queue_drops_;
      continue;
    }
    rx_[head % kRxQueue] = f;
    rx_head_ = head + 1;
    ++rx_frames_;
  }
}

void BxCan::poll() {
  // Bus-off edges are counted here rather than in an interrupt: the state lasts at least
  // 128 x 11 bit times and ABOM leaves it by itself, so a main-loop poll sees every event.
  const bool off = (reg::can1().ESR & kEsrBoff) != 0;
  if (off && !was_bus_off_) ++bus_off_events_;
  was_bus_off_ = off;
  if (!off && running_ && tx_tail_ != tx_head_) {
    const CriticalSection cs;
    fill_mailboxes();
  }
}

CanStatus BxCan::status() const {
  const auto& can = reg::can1();
  const std::uint32_t esr = can.ESR;
  CanStatus s;
  s.running = running_;
  s.bus_off = (esr & kEsrBoff) != 0;
  s.error_passive = (esr & kEsrEpvf) != 0;
  s.error_warning = (esr & kEsrEwgf) != 0;
  s.last_error_code = static_cast<std::uint8_t>((esr >> 4) & 0x7u);
  s.tx_error_count = static_cast<std::uint8_t>(esr >> 16);
  s.rx_error_count = static_cast<std::uint8_t>(esr >> 24);
  s.bus_off_events = bus_off_events_;
  s.rx_fifo_overruns = rx_fifo_overruns_;
  s.rx_queue_drops = rx_queue_drops_;
  s.tx_queue_drops = tx_queue_drops_;
  s.tx_frames = tx_frames_;
  s.rx_frames = rx_frames_;
  return s;
}

}  // namespace vergence::board
