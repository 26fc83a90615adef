// The head-controller application: brings up the board, runs the firmware core's servo tick
// from SysTick (10 kHz) and serves headlink on USART1, USB and CAN from the main loop.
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
#include "vergence/board/link.hpp"
#include "vergence/board/pins.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/system.hpp"
#include "vergence/board/systick.hpp"
#include "vergence/board/usb_device.hpp"
#include "vergence/board/vectors.hpp"
#include "vergence/fw/controller.hpp"
#if defined(VERGENCE_BOARD_PIL)
#include "vergence/board/pil_plant.hpp"
#endif

namespace board = vergence::board;
namespace fw = vergence::fw;

namespace {

constexpr std::uint32_t kServoHz = 10'000;
constexpr std::uint32_t kTickPeriodUs = 1'000'000 / kServoHz;
static_assert(kServoHz == static_cast<std::uint32_t>(fw::kDefaultServoRateHz));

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

headlink::Hello make_hello() {
  headlink::Hello h;
  h.firmware_major = VERGENCE_VERSION_MAJOR;
  h.firmware_minor = VERGENCE_VERSION_MINOR;
  h.firmware_patch = VERGENCE_VERSION_PATCH;
  h.schema_hash = headlink::kSchemaHash;
  h.board_id = static_cast<std::uint16_t>(headlink::image::BoardId::stm32f405_head_controller);
  h.node_id = headlink::kDefaultHeadNodeId;
  h.capabilities = headlink::capability::kStream | headlink::capability::kCanClassic |
                   headlink::capability::kCaptureTrigger | headlink::capability::kOdometry |
                   headlink::capability::kParamStore | headlink::capability::kBootloader;
  return h;
}

#if defined(VERGENCE_BOARD_PIL)
// The PIL scenario, until the core's headlink dispatcher is wired in here: after the host's
// Hello, every axis is enabled; a saccade of the four head axes, a steering move and a drive
// velocity follow; the host feeds the watchdog with Heartbeat. Targets are fixed (the test
// knows them): pan 0.5, elevation -0.3, vergence 0.2 / 0.2 rad, steering 0.3 rad, drive
// 10 rad/s.
struct PilScenario {
  enum class Step : std::uint8_t { wait_hello, enable, move, running } step = Step::wait_hello;
  std::uint64_t at_us = 0;

  void on_message(const fw::ReceivedMessage& m) {
    if (m.message_id == static_cast<std::uint8_t>(headlink::MessageId::heartbeat)) {
      g_controller.heartbeat();
    } else if (m.message_id == static_cast<std::uint8_t>(headlink::MessageId::hello)) {
      headlink::Hello peer;
      if (headlink::decode(m.payload, peer) != headlink::Error::ok) return;
      g_link.send_message(make_hello());
      if (headlink::check_compatible(headlink::local_version(), headlink::version_of(peer)) ==
              headlink::Error::ok &&
          step == Step::wait_hello) {
        step = Step::enable;
      }
    }
  }

  void poll(std::uint64_t now_us) {
    switch (step) {
      case Step::wait_hello:
      case Step::running:
        return;
      case Step::enable:
        g_controller.heartbeat();
        g_controller.request_all(fw::AxisRequest::enable);
        step = Step::move;
        at_us = now_us + 20'000;
        return;
      case Step::move: {
        if (now_us < at_us) return;
        const fw::SaccadeTarget targets[] = {{fw::AxisId::pan, 0.5},
                                             {fw::AxisId::elevation, -0.3},
                                             {fw::AxisId::vergence_left, 0.2},
                                             {fw::AxisId::vergence_right, 0.2}};
        g_controller.saccade(targets);
        g_controller.move_to(fw::AxisId::steering, 0.3);
        g_controller.set_velocity(fw::AxisId::drive, 10.0);
        step = Step::running;
        return;
      }
    }
  }
} g_scenario;
#endif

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

  fw::ControllerConfig config;
  config.servo_hz = kServoHz;
  g_controller.start(config);

  g_link.send_message(make_hello());
#if !defined(VERGENCE_BOARD_PIL)
  board::systick_start(clocks.sysclk_hz, kServoHz);
#endif

  for (;;) {
    fw::ReceivedMessage msg;
    while (g_transport.receive(msg)) {
#if defined(VERGENCE_BOARD_PIL)
      g_scenario.on_message(msg);
#endif
    }
    g_controller.service();
#if defined(VERGENCE_BOARD_PIL)
    g_scenario.poll(g_clock.now_us());
#endif
    board::wait_for_interrupt();
  }
}
