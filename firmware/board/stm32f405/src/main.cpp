// The head-controller application: brings up the board, runs the firmware core's servo tick
// from SysTick (10 kHz) and serves headlink on USART1, USB and CAN from the main loop through
// the core's Dispatcher.
//
// The PIL variant (VERGENCE_BOARD_PIL, head-controller-pil.elf) takes its tick and servo I/O
// from the host's plant over USART2 instead (pil_plant.hpp).
#include <cmath>
#include <cstdint>

#include "headlink/messages.hpp"
#include "vergence/board/board_hal.hpp"
#include "vergence/board/bxcan.hpp"
#include "vergence/board/clock.hpp"
#include "vergence/board/gpio.hpp"
#include "vergence/board/irq.hpp"
#include "vergence/board/iwdg.hpp"
#include "vergence/board/link.hpp"
#include "vergence/board/pins.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/system.hpp"
#include "vergence/board/systick.hpp"
#include "vergence/board/usb_device.hpp"
#include "vergence/board/vectors.hpp"
#include "vergence/fw/controller.hpp"
#include "vergence/fw/dispatcher.hpp"
#include "vergence/fw/faults.hpp"
#include "vergence/fw/params.hpp"
#if defined(VERGENCE_BOARD_PIL)
#include "vergence/board/pil_plant.hpp"
#endif

namespace board = vergence::board;
namespace fw = vergence::fw;

namespace {

constexpr std::uint32_t kServoHz = 10'000;
constexpr std::uint32_t kTickPeriodUs = 1'000'000 / kServoHz;
static_assert(kServoHz == static_cast<std::uint32_t>(fw::kDefaultServoRateHz));

// Independent watchdog: 1.5 s at the nominal LSI (1.02 s .. 2.82 s over the LSI's 17..47 kHz).
// The longest the main loop legitimately stops is a parameter save: a 16 KiB sector erase,
// 0.5 s at most (DS8626), during which the CPU also stalls on the flash, tick included.
constexpr std::uint32_t kWatchdogTimeoutMs = 1'500;
constexpr board::IwdgTiming kWatchdogTiming = board::iwdg_timing(kWatchdogTimeoutMs);
static_assert(kWatchdogTiming.reload != 0);
static_assert(board::iwdg_timeout_ms(kWatchdogTiming, board::kLsiMaxHz) > 1'000);

board::TickClock g_clock(kTickPeriodUs);
board::HostUsart g_uart;
board::UsbDevice g_usb;
board::BxCan g_can;
board::ParamSector g_params;

std::uint64_t link_now_us() {
  return g_clock.now_us();
}
board::Link g_link(headlink::kDefaultHeadNodeId, link_now_us, g_uart, &g_usb, &g_can);
board::LinkTransport g_transport(g_link);

void servo_tick();

#if defined(VERGENCE_BOARD_PIL)
board::pil::PilServoIo g_servo(g_clock, servo_tick);
#else
board::HardwareServoIo g_servo(g_clock);
#endif

fw::Hal g_hal{g_clock, g_servo, g_transport, g_params};
fw::Controller g_controller(g_hal);

#if defined(VERGENCE_BOARD_PIL)
// Where the PIL test's instruction counter starts and stops (tests/pil). Out of line and
// empty, so each is a one-instruction block the plugin can find by its symbol.
extern "C" [[gnu::noinline, gnu::used]] void pil_tick_begin() {
  asm volatile("");
}
extern "C" [[gnu::noinline, gnu::used]] void pil_tick_end() {
  asm volatile("");
}
void servo_tick() {
  pil_tick_begin();
  g_controller.tick();
  pil_tick_end();
}
#else
void servo_tick() {
  g_clock.advance();
  g_controller.tick();
}
#endif

fw::NodeIdentity identity() {
  fw::NodeIdentity id;
  id.node_id = headlink::kDefaultHeadNodeId;
  id.board_id = static_cast<std::uint16_t>(headlink::image::BoardId::stm32f405_head_controller);
  id.firmware_major = VERGENCE_VERSION_MAJOR;
  id.firmware_minor = VERGENCE_VERSION_MINOR;
  id.firmware_patch = VERGENCE_VERSION_PATCH;
  id.capabilities |= headlink::capability::kStream | headlink::capability::kCanClassic |
                     headlink::capability::kBootloader;
  return id;
}

// BootEnter: the dispatcher acks first, so the reset into the bootloader waits a little for the
// ack to leave on whichever transport carried the request.
class BoardServices final : public fw::BoardServices {
 public:
  bool enter_bootloader() override {
    reset_at_us_ = g_clock.now_us() + 20'000;
    return true;
  }
  void poll() {
    if (reset_at_us_ != 0 && g_clock.now_us() >= reset_at_us_) {
      g_link.flush();
      board::reset_into_bootloader(board::BootReason::update_requested);
    }
  }

 private:
  std::uint64_t reset_at_us_ = 0;
};
BoardServices g_board_services;
fw::ControllerConfig g_config;
fw::Dispatcher g_dispatcher(g_controller, g_hal, g_config, &g_board_services);

void start_transports(const board::ClockStatus& clocks) {
  using namespace board::reg::rcc_bits;
  board::reg::set_bits(board::reg::rcc().APB2ENR, kApb2Usart1);
  board::reg::set_bits(board::reg::rcc().APB1ENR, kApb1Can1);
  board::gpio_alternate(board::pins::kUsart1Tx, 7);
  board::gpio_alternate(board::pins::kUsart1Rx, 7, board::Speed::very_high, board::Pull::up);
  g_uart.start(clocks.apb2_hz, {});
  board::irq_enable(board::Irq::usart1, board::priority::kUsart);
  if (clocks.usb_clock_ok()) {
    const auto uid = board::unique_id();
    g_usb.start(VERGENCE_VERSION_MAJOR, VERGENCE_VERSION_MINOR, VERGENCE_VERSION_PATCH, uid.words);
  }
  board::gpio_alternate(board::pins::kCan1Rx, 9, board::Speed::very_high, board::Pull::up);
  board::gpio_alternate(board::pins::kCan1Tx, 9);
  const board::CanFilter filters[] = {
      {std::uint32_t{headlink::kDefaultHeadNodeId} << 11, 0x7Fu << 11, true, 0},
      {std::uint32_t{headlink::kNodeBroadcast} << 11, 0x7Fu << 11, true, 0}};
  g_can.start(clocks.apb1_hz, {}, filters);
}

}  // namespace

void vergence::board::outputs_safe_state() {
  // Bridges off first (enable lines low), then the PWM main outputs.
  reg::gpio(static_cast<unsigned>(pins::kEnablePort)).BSRR = 0x3Fu << 16;
  reg::clear_bits(reg::tim(reg::kTim1).BDTR, reg::tim_bits::kBdtrMoe);
  reg::clear_bits(reg::tim(reg::kTim8).BDTR, reg::tim_bits::kBdtrMoe);
}

#if defined(VERGENCE_BOARD_PIL)
extern "C" void USART2_IRQHandler() {
  g_servo.on_irq();
}
#else
extern "C" void SysTick_Handler() {
  servo_tick();
}
extern "C" void EXTI0_IRQHandler() {
  board::exti_take_pending(0);
  g_servo.on_soft_encoder_edge(0);
}
extern "C" void EXTI1_IRQHandler() {
  board::exti_take_pending(1);
  g_servo.on_soft_encoder_edge(0);
}
extern "C" void EXTI2_IRQHandler() {
  board::exti_take_pending(2);
  g_servo.on_soft_encoder_edge(1);
}
extern "C" void EXTI3_IRQHandler() {
  board::exti_take_pending(3);
  g_servo.on_soft_encoder_edge(1);
}
extern "C" void EXTI9_5_IRQHandler() {
  if (board::exti_take_pending(board::pins::kCameraTrigger.number)) g_servo.on_camera_trigger();
}
#endif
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

int main() {
  const board::ClockStatus clocks = board::configure_clocks();
  (void)board::take_reset_cause();
  board::outputs_safe_state();
#if defined(VERGENCE_BOARD_PIL)
  g_servo.start(clocks.apb1_hz);
#else
  g_servo.start(clocks.apb1_hz * 2, clocks.apb2_hz * 2);
#endif
  start_transports(clocks);

  // Parameters from the store; a damaged store leaves the defaults and a latched fault.
  const fw::ParamLoadResult params = fw::load_params(g_params, g_config);
  g_config.servo_hz = kServoHz;
  g_controller.start(g_config, params.fault() ? fw::fault::parameter_store_corrupt : 0u);
  g_dispatcher.begin(identity(), params.boot_counter);
#if !defined(VERGENCE_BOARD_PIL)
  board::systick_start(clocks.sysclk_hz, kServoHz);
#endif

  // From here on a hung main loop or a dead servo tick resets the chip: the main loop kicks
  // the watchdog only when the tick has run since the last kick. (In the PIL image the tick is
  // the host plant's frame, so a real IWDG would reset a board whose plant goes silent; QEMU
  // does not model the IWDG.)
  (void)board::iwdg_start(kWatchdogTiming);
  std::uint32_t ticks_at_kick = g_controller.tick_count();
  for (;;) {
    g_dispatcher.poll();
    g_board_services.poll();
    const std::uint32_t ticks = g_controller.tick_count();
    if (ticks != ticks_at_kick) {
      ticks_at_kick = ticks;
      board::iwdg_refresh();
    }
    board::wait_for_interrupt();
  }
}
