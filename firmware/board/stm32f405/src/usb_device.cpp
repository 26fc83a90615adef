#include "vergence/board/usb_device.hpp"

#include "vergence/board/gpio.hpp"
#include "vergence/board/irq.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board {
namespace {

using namespace reg::otg_bits;

constexpr std::uint32_t kRxFifoWords = 128;
constexpr std::uint32_t kTx0FifoWords = 16;
constexpr std::uint32_t kTx1FifoWords = 64;
constexpr std::uint32_t kBusyPolls = 200'000;

template <typename Pred>
bool poll_until(Pred done) {
  for (std::uint32_t i = 0; i < kBusyPolls; ++i) {
    if (done()) return true;
  }
  return false;
}

void write_fifo(unsigned ep, std::span<const std::uint8_t> data) {
  auto& fifo = reg::otg_fifo(ep);
  for (std::size_t i = 0; i < data.size(); i += 4) {
    std::uint32_t w = 0;
    for (std::size_t k = 0; k < 4 && i + k < data.size(); ++k) {
      w |= std::uint32_t{data[i + k]} << (8 * k);
    }
    fifo = w;
  }
}

// Reads `bytes` from the shared receive FIFO into `out` (which may be shorter: the rest is
// discarded, as the FIFO must always be drained by the packet's byte count).
void read_fifo(std::size_t bytes, std::span<std::uint8_t> out) {
  auto& fifo = reg::otg_fifo(0);
  for (std::size_t i = 0; i < bytes; i += 4) {
    const std::uint32_t w = fifo;
    for (std::size_t k = 0; k < 4 && i + k < bytes; ++k) {
      if (i + k < out.size()) out[i + k] = static_cast<std::uint8_t>(w >> (8 * k));
    }
  }
}

constexpr std::uint8_t kGetStatus = 0, kClearFeature = 1, kSetAddress = 5, kGetDescriptor = 6,
                       kGetConfiguration = 8, kSetConfiguration = 9, kGetInterface = 10,
                       kSetInterface = 11;

}  // namespace

bool UsbDevice::start(std::uint8_t fw_major, std::uint8_t fw_minor, std::uint8_t fw_patch,
                      const std::uint32_t (&unique_id)[3]) {
  device_desc_ = usb::device_descriptor(fw_major, fw_minor, fw_patch);
  const auto serial = usb::serial_number(unique_id);
  usb::string_descriptor(std::string_view(serial.data(), serial.size()), serial_desc_);

  reg::set_bits(reg::rcc().AHB2ENR, reg::rcc_bits::kAhb2OtgFs);
  gpio_enable_clock(Port::a);
  gpio_alternate(Pin{Port::a, 11}, 10);  // OTG_FS_DM
  gpio_alternate(Pin{Port::a, 12}, 10);  // OTG_FS_DP

  auto& otg = reg::otg_fs();
  if (!poll_until([&] { return (otg.GRSTCTL & kGrstAhbidl) != 0; })) return false;
  reg::set_bits(otg.GRSTCTL, kGrstCsrst);
  if (!poll_until([&] { return (otg.GRSTCTL & kGrstCsrst) == 0; })) return false;
  // Device mode, embedded FS PHY, turnaround 6 for HCLK >= 32 MHz (RM0090 §34.16.2 table).
  otg.GUSBCFG = kGusbPhysel | kGusbFdmod | (6u << kGusbTrdtShift);
  for (std::uint32_t i = 0; i < 1'000'000u; ++i) {
    asm volatile("nop");  // forcing the mode takes up to 25 ms to apply (RM0090 GUSBCFG.FDMOD)
  }
  // The board is bus powered through the connector it is plugged into; VBUS is not sensed
  // (PA9 carries USART1 TX).
  otg.GCCFG = kGccfgPwrdwn | kGccfgNovbussens;
  otg.PCGCCTL = 0;
  otg.DCFG = kDcfgDspdFull;
  otg.GRXFSIZ = kRxFifoWords;
  otg.DIEPTXF0 = (kTx0FifoWords << 16) | kRxFifoWords;
  otg.DIEPTXF[0] = (kTx1FifoWords << 16) | (kRxFifoWords + kTx0FifoWords);
  otg.GRSTCTL = kGrstTxfflsh | kGrstTxfnumAll;
  poll_until([&] { return (otg.GRSTCTL & kGrstTxfflsh) == 0; });
  otg.GRSTCTL = kGrstRxfflsh;
  poll_until([&] { return (otg.GRSTCTL & kGrstRxfflsh) == 0; });
  otg.DIEPMSK = kEpintXfrc;
  otg.DOEPMSK = kEpintXfrc | kEpintStup;
  otg.GINTSTS = 0xFFFF'FFFFu;
  otg.GINTMSK = kGintUsbrst | kGintEnumdne | kGintRxflvl | kGintIepint | kGintOepint |
                kGintUsbsusp | kGintWkupint;
  otg.GAHBCFG = kGahbGint;
  reg::clear_bits(otg.DCTL, kDctlSdis);  // connect: pull-up on DP
  irq_enable(Irq::otg_fs, priority::kUsb);
  return true;
}

std::size_t UsbDevice::read(std::span<std::uint8_t> out) {
  const std::size_t n = rx_.pop(out);
  if (configured_ && !out_armed_ && rx_.free_space() >= usb::kMaxPacket) {
    const CriticalSection cs;
    if (!out_armed_) arm_bulk_out();
  }
  return n;
}

std::size_t UsbDevice::write(std::span<const std::uint8_t> bytes) {
  if (!configured_) {
    counters_.tx_dropped += static_cast<std::uint32_t>(bytes.size());
    return 0;
  }
  const std::size_t n = tx_.push(bytes);
  counters_.tx_dropped += static_cast<std::uint32_t>(bytes.size() - n);
  const CriticalSection cs;
  if (!in_busy_) kick_bulk_in();
  return n;
}

void UsbDevice::on_irq() {
  auto& otg = reg::otg_fs();
  const std::uint32_t sts = otg.GINTSTS & otg.GINTMSK;
  if ((sts & kGintUsbrst) != 0) {
    otg.GINTSTS = kGintUsbrst;
    on_reset();
  }
  if ((sts & kGintEnumdne) != 0) {
    otg.GINTSTS = kGintEnumdne;
    reg::modify(otg.IN[0].DIEPCTL, 0x3u, 0);  // EP0 max packet 64
    otg.DCTL = otg.DCTL | (1u << 8);          // CGINAK
  }
  if ((sts & kGintRxflvl) != 0) on_rx_fifo();
  if ((sts & kGintOepint) != 0) {
    const std::uint32_t daint = otg.DAINT;
    if ((daint & (1u << 16)) != 0) {
      const std::uint32_t ep_int = otg.OUT[0].DOEPINT;
      otg.OUT[0].DOEPINT = ep_int;
      if ((ep_int & kEpintStup) != 0) on_setup();
      // Keep EP0 ready for the next SETUP or status stage.
      otg.OUT[0].DOEPTSIZ = kDoeptsiz0Stupcnt3 | (1u << kTsizPktcntShift) | usb::kMaxPacket;
      otg.OUT[0].DOEPCTL = otg.OUT[0].DOEPCTL | kEpctlEpena | kEpctlCnak;
    }
    if ((daint & (1u << 17)) != 0) {
      const std::uint32_t ep_int = otg.OUT[1].DOEPINT;
      otg.OUT[1].DOEPINT = ep_int;
      if ((ep_int & kEpintXfrc) != 0) {
        out_armed_ = false;
        if (rx_.free_space() >= usb::kMaxPacket) arm_bulk_out();
      }
    }
  }
  if ((sts & kGintIepint) != 0) {
    const std::uint32_t daint = otg.DAINT;
    if ((daint & 1u) != 0) otg.IN[0].DIEPINT = otg.IN[0].DIEPINT;
    if ((daint & 2u) != 0) {
      const std::uint32_t ep_int = otg.IN[1].DIEPINT;
      otg.IN[1].DIEPINT = ep_int;
      if ((ep_int & kEpintXfrc) != 0) {
        in_busy_ = false;
        kick_bulk_in();
      }
    }
  }
  if ((sts & kGintUsbsusp) != 0) otg.GINTSTS = kGintUsbsusp;
  if ((sts & kGintWkupint) != 0) otg.GINTSTS = kGintWkupint;
}

void UsbDevice::on_reset() {
  auto& otg = reg::otg_fs();
  ++counters_.resets;
  configured_ = false;
  configuration_ = 0;
  out_armed_ = false;
  in_busy_ = false;
  for (auto& ep : otg.OUT)
    ep.DOEPCTL = ep.DOEPCTL | kEpctlSnak;
  otg.DAINTMSK = (1u << 0) | (1u << 1) | (1u << 16) | (1u << 17);
  reg::modify(otg.DCFG, kDcfgDadMask, 0);
  otg.GRSTCTL = kGrstTxfflsh | kGrstTxfnumAll;
  poll_until([&] { return (otg.GRSTCTL & kGrstTxfflsh) == 0; });
  otg.OUT[0].DOEPTSIZ = kDoeptsiz0Stupcnt3 | (1u << kTsizPktcntShift) | usb::kMaxPacket;
  otg.OUT[0].DOEPCTL = otg.OUT[0].DOEPCTL | kEpctlEpena | kEpctlCnak;
}

void UsbDevice::on_rx_fifo() {
  auto& otg = reg::otg_fs();
  const std::uint32_t status = otg.GRXSTSP;
  const unsigned ep = status & kRxstsEpnumMask;
  const std::size_t bytes = (status & kRxstsBcntMask) >> kRxstsBcntShift;
  const std::uint32_t kind = (status & kRxstsPktstsMask) >> kRxstsPktstsShift;
  if (kind == kPktstsSetupData) {
    read_fifo(bytes, setup_);
  } else if (kind == kPktstsOutData && bytes > 0) {
    if (ep == 1) {
      read_fifo(bytes, scratch_);
      rx_.push(std::span<const std::uint8_t>(scratch_.data(), bytes > 64 ? 64 : bytes));
    } else {
      read_fifo(bytes, {});  // EP0 OUT data: no request of ours has a data stage
    }
  }
}

void UsbDevice::ep0_send(std::span<const std::uint8_t> data) {
  auto& otg = reg::otg_fs();
  otg.IN[0].DIEPTSIZ = (1u << kTsizPktcntShift) | static_cast<std::uint32_t>(data.size());
  otg.IN[0].DIEPCTL = otg.IN[0].DIEPCTL | kEpctlEpena | kEpctlCnak;
  write_fifo(0, data);
}

void UsbDevice::ep0_stall() {
  auto& otg = reg::otg_fs();
  ++counters_.stalls;
  otg.IN[0].DIEPCTL = otg.IN[0].DIEPCTL | kEpctlStall;
  otg.OUT[0].DOEPCTL = otg.OUT[0].DOEPCTL | kEpctlStall;
}

void UsbDevice::on_setup() {
  ++counters_.setups;
  const auto s = usb::parse_setup(std::span<const std::uint8_t, 8>(setup_));
  auto reply = [&](std::span<const std::uint8_t> d) {
    ep0_send(d.first(d.size() < s.length ? d.size() : s.length));
  };
  const std::uint8_t type = s.request_type & 0x60u;  // standard = 0
  if (type != 0) {
    ep0_stall();
    return;
  }
  switch (s.request) {
    case kGetDescriptor: {
      const auto kind = static_cast<std::uint8_t>(s.value >> 8);
      const auto index = static_cast<std::uint8_t>(s.value & 0xFF);
      if (kind == 1) {
        reply(device_desc_);
      } else if (kind == 2) {
        static constexpr auto kConfig = usb::configuration_descriptor();
        reply(kConfig);
      } else if (kind == 3) {
        std::size_t n = 0;
        switch (index) {
          case usb::kLangIds:
            reply(usb::kLanguageDescriptor);
            return;
          case usb::kManufacturerIndex:
            n = usb::string_descriptor(usb::kManufacturer, scratch_);
            break;
          case usb::kProductIndex:
            n = usb::string_descriptor(usb::kProduct, scratch_);
            break;
          case usb::kSerialIndex:
            reply(serial_desc_);
            return;
          case usb::kInterfaceIndex:
            n = usb::string_descriptor(usb::kInterfaceName, scratch_);
            break;
          default:
            break;
        }
        if (n == 0) {
          ep0_stall();
        } else {
          reply(std::span<const std::uint8_t>(scratch_.data(), n));
        }
      } else {
        ep0_stall();  // device qualifier etc.: a full-speed-only device stalls them
      }
      return;
    }
    case kSetAddress:
      // This core takes the address at once and answers the status stage with it already set.
      reg::modify(reg::otg_fs().DCFG, reg::otg_bits::kDcfgDadMask,
                  std::uint32_t{s.value & 0x7Fu} << reg::otg_bits::kDcfgDadShift);
      ep0_send({});
      return;
    case kSetConfiguration:
      if (s.value > 1) {
        ep0_stall();
        return;
      }
      configuration_ = static_cast<std::uint8_t>(s.value);
      configure_bulk(configuration_ == 1);
      ep0_send({});
      return;
    case kGetConfiguration:
      scratch_[0] = configuration_;
      reply(std::span<const std::uint8_t>(scratch_.data(), 1));
      return;
    case kGetStatus:
      scratch_[0] = 0;
      scratch_[1] = 0;
      reply(std::span<const std::uint8_t>(scratch_.data(), 2));
      return;
    case kGetInterface:
      scratch_[0] = 0;
      reply(std::span<const std::uint8_t>(scratch_.data(), 1));
      return;
    case kSetInterface:
      if (s.value != 0) {
        ep0_stall();
      } else {
        ep0_send({});
      }
      return;
    case kClearFeature:
      // ENDPOINT_HALT on a bulk endpoint: clear the stall and reset the data toggle.
      if ((s.request_type & 0x1Fu) == 2 && s.value == 0) {
        auto& otg = reg::otg_fs();
        if ((s.index & 0x7Fu) == 1) {
          if ((s.index & 0x80u) != 0) {
            otg.IN[1].DIEPCTL = (otg.IN[1].DIEPCTL & ~kEpctlStall) | kEpctlSd0pid;
          } else {
            otg.OUT[1].DOEPCTL = (otg.OUT[1].DOEPCTL & ~kEpctlStall) | kEpctlSd0pid;
          }
        }
        ep0_send({});
      } else {
        ep0_stall();
      }
      return;
    default:
      ep0_stall();
      return;
  }
}

void UsbDevice::configure_bulk(bool on) {
  auto& otg = reg::otg_fs();
  if (!on) {
    configured_ = false;
    otg.IN[1].DIEPCTL = 0;
    otg.OUT[1].DOEPCTL = 0;
    return;
  }
  otg.IN[1].DIEPCTL =
      kEpctlUsbaep | kEpctlTypeBulk | (1u << kEpctlTxfnumShift) | kEpctlSd0pid | usb::kMaxPacket;
  otg.OUT[1].DOEPCTL = kEpctlUsbaep | kEpctlTypeBulk | kEpctlSd0pid | usb::kMaxPacket;
  configured_ = true;
  in_busy_ = false;
  arm_bulk_out();
  kick_bulk_in();
}

void UsbDevice::arm_bulk_out() {
  auto& otg = reg::otg_fs();
  otg.OUT[1].DOEPTSIZ = (1u << kTsizPktcntShift) | usb::kMaxPacket;
  otg.OUT[1].DOEPCTL = otg.OUT[1].DOEPCTL | kEpctlEpena | kEpctlCnak;
  out_armed_ = true;
}

// Sends the next packet from the ring; after a full 64-byte packet that emptied the ring, a
// zero-length packet ends the host's transfer.
void UsbDevice::kick_bulk_in() {
  if (!configured_ || in_busy_) return;
  std::array<std::uint8_t, usb::kMaxPacket> packet{};
  const std::size_t n = tx_.pop(packet);
  if (n == 0 && !last_in_full_) return;
  auto& otg = reg::otg_fs();
  otg.IN[1].DIEPTSIZ = (1u << kTsizPktcntShift) | static_cast<std::uint32_t>(n);
  otg.IN[1].DIEPCTL = otg.IN[1].DIEPCTL | kEpctlEpena | kEpctlCnak;
  write_fifo(1, std::span<const std::uint8_t>(packet.data(), n));
  last_in_full_ = n == usb::kMaxPacket;
  in_busy_ = true;
}

}  // namespace vergence::board
