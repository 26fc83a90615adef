#include "vergence/board/board_hal.hpp"

#include <cstdlib>

#include "headlink/messages.hpp"
#include "vergence/board/flash.hpp"
#include "vergence/board/gpio.hpp"
#include "vergence/board/irq.hpp"
#include "vergence/board/pins.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/systick.hpp"

namespace vergence::board {

std::uint64_t TickClock::ticks() const {
  const CriticalSection cs;  // a 64-bit read is two loads
  return ticks_;
}

std::uint64_t TickClock::now_us() const {
#if defined(VERGENCE_BOARD_PIL)
  return ticks() * tick_period_us_;
#else
  std::uint64_t t = 0;
  std::uint32_t cycles = 0;
  {
    const CriticalSection cs;
    t = ticks_;
    cycles = systick_elapsed_cycles();
    // A tick that fell due while masked has not been counted yet: count it here.
    if ((reg::scb().ICSR & reg::scb_bits::kIcsrPendstset) != 0) {
      ++t;
      cycles = systick_elapsed_cycles();
    }
  }
  const std::uint32_t reload = systick_reload() + 1;
  // The servo tick reads this every tick: keep the fraction's division 32-bit (one UDIV)
  // whenever cycles · period fits, as it does at any servo rate above 200 Hz (cycles < reload
  // = core clock / rate), instead of a 64-bit division in the runtime library.
  const std::uint64_t scaled = std::uint64_t{cycles} * tick_period_us_;
  const std::uint64_t fraction_us =
      scaled <= 0xFFFF'FFFFu ? static_cast<std::uint32_t>(scaled) / reload : scaled / reload;
  return t * tick_period_us_ + fraction_us;
#endif
}

void HardwareServoIo::start(std::uint32_t apb1_timer_hz, std::uint32_t apb2_timer_hz) {
  (void)apb1_timer_hz;
  using namespace reg::rcc_bits;
  for (const Port p : {Port::a, Port::b, Port::c, Port::d, Port::e, Port::f, Port::g}) {
    gpio_enable_clock(p);
  }
  reg::set_bits(reg::rcc().APB1ENR, kApb1Tim2 | kApb1Tim3 | kApb1Tim4 | kApb1Tim5);
  reg::set_bits(reg::rcc().APB2ENR, kApb2Tim1 | kApb2Tim8 | kApb2Syscfg);

  // Enables and directions low (bridges off) before anything else is configured.
  for (std::uint8_t i = 0; i < pins::kAxes; ++i) {
    gpio_output(Pin{pins::kEnablePort, i}, false);
    gpio_output(Pin{pins::kDirectionPort, i}, false);
  }
  gpio_output(pins::kStatusLed, false);
  gpio_output(pins::kFaultLed, false);
  for (std::uint8_t i = 0; i < 12; ++i)
    gpio_input(Pin{pins::kLimitPort, i}, Pull::up);
  for (std::uint8_t i = 0; i < pins::kAxes; ++i)
    gpio_input(Pin{pins::kIndexPort, i}, Pull::down);
  gpio_input(pins::kEmergencyStop, Pull::up);

  for (std::size_t i = 0; i < pins::kHardwareEncoders; ++i) {
    const auto& e = pins::kEncoders[i];
    gpio_alternate(e.a, e.af, Speed::low, Pull::up);
    gpio_alternate(e.b, e.af, Speed::low, Pull::up);
    encoders_[i].start();
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& lines = pins::kSoftEncoders[k];
    gpio_input(lines[0], Pull::up);
    gpio_input(lines[1], Pull::up);
    soft_[k].reset(gpio_read(lines[0]), gpio_read(lines[1]));
    exti_route(lines[0], Edge::both);
    exti_route(lines[1], Edge::both);
  }
  for (const Irq irq : {Irq::exti0, Irq::exti1, Irq::exti2, Irq::exti3}) {
    irq_enable(irq, priority::kEncoderEdges);
  }
  gpio_input(pins::kCameraTrigger, Pull::down);
  exti_route(pins::kCameraTrigger, Edge::rising);
  // The trigger latches positions: same priority as the tick so that neither splits the other.
  irq_enable(Irq::exti9_5, priority::kServoTick);

  for (const auto& p : pins::kPwm)
    gpio_alternate(p.pin, p.af, Speed::high);
  pwm1_.start(apb2_timer_hz, pins::kPwmHz);
  pwm8_.start(apb2_timer_hz, pins::kPwmHz);
  pwm1_.enable_outputs(true);  // compares are 0 and every bridge is disabled
  pwm8_.enable_outputs(true);
}

void HardwareServoIo::read_servo_inputs(fw::ServoInputs& in) {
  in.now_us = clock_.now_us();
  for (std::size_t i = 0; i < 4; ++i)
    in.encoder_counts[i] = encoders_[i].count();
  in.encoder_counts[4] = soft_[0].count();
  in.encoder_counts[5] = soft_[1].count();
  const std::uint32_t limits = reg::gpio(static_cast<unsigned>(pins::kLimitPort)).IDR;
  const std::uint32_t g = reg::gpio(static_cast<unsigned>(pins::kIndexPort)).IDR;
  in.gpio_in = (limits & 0x3Fu) | (((limits >> 6) & 0x3Fu) << 8) | ((g & 0x3Fu) << 16) |
               (((g >> pins::kEmergencyStop.number) & 1u) << 24);
  in.camera_trigger_edges = trigger_edges_;
  in.camera_trigger_time_us = trigger_us_;
}

void HardwareServoIo::write_servo_outputs(const fw::ServoOutputs& out) {
  std::uint32_t dir_set = 0, dir_clear = 0, en_set = 0, en_clear = 0;
  for (std::size_t i = 0; i < pins::kAxes; ++i) {
    const std::int32_t d = out.pwm_duty[i];
    const auto magnitude = static_cast<std::uint32_t>(d < 0 ? -d : d);
    AdvancedPwm& pwm = pins::kPwm[i].timer == reg::kTim1 ? pwm1_ : pwm8_;
    pwm.set_compare(pins::kPwm[i].channel,
                    magnitude * pwm.period() / static_cast<std::uint32_t>(fw::kPwmDutyFullScale));
    (d < 0 ? dir_set : dir_clear) |= 1u << i;
    ((out.gpio_out & fw::gpio_out::axis_enable(i)) != 0 ? en_set : en_clear) |= 1u << i;
  }
  reg::gpio(static_cast<unsigned>(pins::kDirectionPort)).BSRR = dir_set | (dir_clear << 16);
  reg::gpio(static_cast<unsigned>(pins::kEnablePort)).BSRR = en_set | (en_clear << 16);
  gpio_write(pins::kStatusLed, (out.gpio_out & fw::gpio_out::status_led) != 0);
  gpio_write(pins::kFaultLed, (out.gpio_out & fw::gpio_out::fault_led) != 0);
}

void HardwareServoIo::on_soft_encoder_edge(unsigned axis_offset) {
  const auto& lines = pins::kSoftEncoders[axis_offset & 1u];
  soft_[axis_offset & 1u].on_edge(gpio_read(lines[0]), gpio_read(lines[1]));
}

void HardwareServoIo::on_camera_trigger() {
  trigger_us_ = clock_.now_us();
  trigger_edges_ = trigger_edges_ + 1;
}

bool LinkTransport::receive(fw::ReceivedMessage& out) {
  LinkMessage m;
  if (!link_.receive(m)) return false;
  out.message_id = m.message_id;
  out.payload = m.payload;
  out.source_node = m.source;
  out.received_us = m.received_us;
  return true;
}

bool LinkTransport::send(std::uint16_t message_id, std::span<const std::uint8_t> payload) {
  if (message_id > 0xFF) return false;
  return link_.send(static_cast<std::uint8_t>(message_id), payload);
}

bool ParamSector::read(std::size_t offset, std::span<std::uint8_t> out) {
  if (offset > layout::kParamsBytes || out.size() > layout::kParamsBytes - offset) return false;
  const auto* p = reinterpret_cast<const volatile std::uint8_t*>(layout::kParamsABase + offset);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = p[i];
  return true;
}

bool ParamSector::erase() {
  return flash_erase_sector(layout::kParamsABase) == FlashResult::ok;
}

bool ParamSector::write(std::size_t offset, std::span<const std::uint8_t> data) {
  if (offset > layout::kParamsBytes || data.size() > layout::kParamsBytes - offset) return false;
  if (offset % 4 != 0) return false;
  return flash_program(layout::kParamsABase + static_cast<std::uint32_t>(offset), data) ==
         FlashResult::ok;
}

}  // namespace vergence::board
