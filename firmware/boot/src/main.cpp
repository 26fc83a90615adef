// The bootloader of the STM32F405 head controller. At reset it checks the application slot
// (Updater::check_slot) and jumps to it, unless the application asked for the bootloader or the
// slot is not valid. Then it serves headlink's boot_* messages on USART1, USB and CAN
// (boot::Server, the same code the HIL emulator's bootloader runs).
#include <cstdint>
#include <type_traits>

#include "headlink/messages.hpp"
#include "vergence/board/bxcan.hpp"
#include "vergence/board/clock.hpp"
#include "vergence/board/flash.hpp"
#include "vergence/board/flash_layout.hpp"
#include "vergence/board/gpio.hpp"
#include "vergence/board/irq.hpp"
#include "vergence/board/link.hpp"
#include "vergence/board/pins.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/system.hpp"
#include "vergence/board/systick.hpp"
#include "vergence/board/usb_device.hpp"
#include "vergence/board/vectors.hpp"
#include "vergence/boot/server.hpp"
#include "vergence/boot/updater.hpp"

namespace board = vergence::board;
namespace layout = vergence::board::layout;

namespace {

class InternalFlash final : public vergence::boot::FlashDevice {
 public:
  bool erase_sector(std::uint32_t sector_base) override {
    return board::flash_erase_sector(sector_base) == board::FlashResult::ok;
  }
  bool program(std::uint32_t address, std::span<const std::uint8_t> data) override {
    return board::flash_program(address, data) == board::FlashResult::ok;
  }
  std::span<const std::uint8_t> read(std::uint32_t address, std::size_t bytes) const override {
    if (!layout::within(address, static_cast<std::uint32_t>(bytes), layout::kFlashBase,
                        layout::kFlashBytes)) {
      return {};
    }
    return {reinterpret_cast<const std::uint8_t*>(address), bytes};
  }
};

constexpr vergence::boot::SectorSpan kSlotSectors[] = {{0x0801'0000u, 64u * 1024u},
                                                       {0x0802'0000u, 128u * 1024u}};

constexpr std::uint32_t kTickHz = 1000;
volatile std::uint32_t g_ms = 0;

std::uint64_t now_us() {
  std::uint32_t ms = 0, cycles = 0;
  do {
    ms = g_ms;
    cycles = board::systick_elapsed_cycles();
  } while (ms != g_ms);
  const std::uint32_t cycles_per_us = board::clock_status().sysclk_hz / 1'000'000u;
  return std::uint64_t{ms} * 1000u + (cycles_per_us == 0 ? 0u : cycles / cycles_per_us);
}

board::HostUsart g_uart;
board::UsbDevice g_usb;
board::BxCan g_can;

// Hands the core to the application: nothing but the clocks has been touched, so only the
// vector table, the stack pointer and the entry are set.
[[noreturn]] void jump_to_application(const vergence::boot::SlotCheck& slot) {
  asm volatile("cpsid i" ::: "memory");
  board::systick_stop();
  for (unsigned i = 0; i < 8; ++i) {
    board::reg::nvic().ICER[i] = 0xFFFF'FFFFu;
    board::reg::nvic().ICPR[i] = 0xFFFF'FFFFu;
  }
  board::reg::scb().VTOR = layout::kAppVectorsBase;
  asm volatile(
      "dsb\n isb\n"
      "msr msp, %0\n"
      "cpsie i\n"
      "bx %1\n"
      :
      : "r"(slot.initial_sp), "r"(slot.reset_vector)
      : "memory");
  __builtin_unreachable();
}

headlink::Hello make_hello() {
  headlink::Hello h;
  h.firmware_major = VERGENCE_VERSION_MAJOR;
  h.firmware_minor = VERGENCE_VERSION_MINOR;
  h.firmware_patch = VERGENCE_VERSION_PATCH;
  h.schema_hash = headlink::kSchemaHash;
  h.board_id = static_cast<std::uint16_t>(headlink::image::BoardId::stm32f405_head_controller);
  h.node_id = headlink::kDefaultHeadNodeId;
  h.capabilities = headlink::capability::kStream | headlink::capability::kCanClassic |
                   headlink::capability::kBootloader;
  return h;
}

// The server's replies go out on every transport the link has.
class LinkSink final : public vergence::boot::ReplySink {
 public:
  explicit LinkSink(board::Link& link) : link_(link) {}
  void send(const headlink::Hello& m) override { link_.send_message(m); }
  void send(const headlink::BootAck& m) override { link_.send_message(m); }
  void send(const headlink::Ack& m) override { link_.send_message(m); }
  void send(const headlink::NodeStatus& m) override { link_.send_message(m); }

 private:
  board::Link& link_;
};

}  // namespace

extern "C" void SysTick_Handler() {
  g_ms = g_ms + 1;
}
extern "C" void USART1_IRQHandler() {
  g_uart.on_irq();
}
extern "C" void OTG_FS_IRQHandler() {
  g_usb.on_irq();
}
extern "C" void CAN1_TX_IRQHandler() {
  g_can.on_tx_irq();
}
extern "C" void CAN1_RX0_IRQHandler() {
  g_can.on_rx0_irq();
}

// Nothing in the bootloader drives a motor; the pins are still at their reset state (inputs).
void vergence::board::outputs_safe_state() {}

int main() {
  const board::ClockStatus clocks = board::configure_clocks();
  const board::BootReason reason = board::take_boot_request();

  InternalFlash flash;
  const vergence::boot::UpdaterConfig config{layout::kAppSlot, kSlotSectors, layout::kSramBase,
                                             layout::kSramBytes};
  vergence::boot::Updater updater(flash, config);
  const auto slot = updater.check_slot();
  if (reason == board::BootReason::none && slot.valid()) jump_to_application(slot);

  // Staying: bring up the transports.
  board::systick_start(clocks.sysclk_hz, kTickHz);
  using namespace board::reg::rcc_bits;
  board::reg::set_bits(board::reg::rcc().APB2ENR, kApb2Usart1);
  board::reg::set_bits(board::reg::rcc().APB1ENR, kApb1Can1);
  board::gpio_enable_clock(board::Port::a);
  board::gpio_enable_clock(board::Port::b);
  board::gpio_alternate(board::pins::kUsart1Tx, 7);
  board::gpio_alternate(board::pins::kUsart1Rx, 7, board::Speed::very_high, board::Pull::up);
  g_uart.start(clocks.apb2_hz, {});
  board::irq_enable(board::Irq::usart1, board::priority::kUsart);

  board::UsbDevice* usb = nullptr;
  if (clocks.usb_clock_ok()) {
    const auto uid = board::unique_id();
    if (g_usb.start(VERGENCE_VERSION_MAJOR, VERGENCE_VERSION_MINOR, VERGENCE_VERSION_PATCH,
                    uid.words)) {
      usb = &g_usb;
    }
  }
  board::BxCan* can = nullptr;
  board::gpio_alternate(board::pins::kCan1Rx, 9, board::Speed::very_high, board::Pull::up);
  board::gpio_alternate(board::pins::kCan1Tx, 9);
  const board::CanFilter filters[] = {
      {std::uint32_t{headlink::kDefaultHeadNodeId} << 11, 0x7Fu << 11, true, 0},
      {std::uint32_t{headlink::kNodeBroadcast} << 11, 0x7Fu << 11, true, 0}};
  if (g_can.start(clocks.apb1_hz, {}, filters)) can = &g_can;

  board::Link link(headlink::kDefaultHeadNodeId, now_us, g_uart, usb, can);
  LinkSink sink(link);
  vergence::boot::Server server(updater, make_hello(), sink);
  server.begin(now_us());
  for (;;) {
    board::LinkMessage msg;
    while (link.receive(msg))
      server.handle(msg.message_id, msg.payload, now_us());
    const std::uint64_t now = now_us();
    server.poll(now);
    if (server.reset_due(now) && g_uart.tx_idle()) {
      // A reset starts the application through the full check above.
      board::system_reset();
    }
    board::wait_for_interrupt();
  }
}
