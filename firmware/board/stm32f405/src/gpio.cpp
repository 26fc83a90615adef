#include "vergence/board/gpio.hpp"

namespace vergence::board {
namespace {

reg::Gpio& port_regs(Pin pin) {
  return reg::gpio(static_cast<unsigned>(pin.port));
}

void set_field2(reg::Word& r, unsigned pin, std::uint32_t value) {
  reg::modify(r, 0x3u << (2 * pin), (value & 0x3u) << (2 * pin));
}

}  // namespace

void gpio_enable_clock(Port port) {
  reg::set_bits(reg::rcc().AHB1ENR, reg::rcc_bits::kAhb1Gpio(static_cast<unsigned>(port)));
  (void)reg::rcc().AHB1ENR;  // RM0090 §7.3.x errata: a dummy read after enabling a clock
}

void gpio_output(Pin pin, bool initial_level, Speed speed, bool open_drain) {
  auto& g = port_regs(pin);
  gpio_write(pin, initial_level);
  reg::modify(g.OTYPER, 1u << pin.number, open_drain ? (1u << pin.number) : 0u);
  set_field2(g.OSPEEDR, pin.number, static_cast<std::uint32_t>(speed));
  set_field2(g.PUPDR, pin.number, 0);
  set_field2(g.MODER, pin.number, 1);
}

void gpio_input(Pin pin, Pull pull) {
  auto& g = port_regs(pin);
  set_field2(g.PUPDR, pin.number, static_cast<std::uint32_t>(pull));
  set_field2(g.MODER, pin.number, 0);
}

void gpio_alternate(Pin pin, std::uint8_t function, Speed speed, Pull pull) {
  auto& g = port_regs(pin);
  const unsigned idx = pin.number / 8u;
  const unsigned shift = 4u * (pin.number % 8u);
  reg::modify(g.AFR[idx], 0xFu << shift, std::uint32_t{function & 0xFu} << shift);
  set_field2(g.OSPEEDR, pin.number, static_cast<std::uint32_t>(speed));
  set_field2(g.PUPDR, pin.number, static_cast<std::uint32_t>(pull));
  set_field2(g.MODER, pin.number, 2);
}

void exti_route(Pin pin, Edge edge) {
  reg::set_bits(reg::rcc().APB2ENR, reg::rcc_bits::kApb2Syscfg);
  const unsigned line = pin.number;
  const unsigned shift = 4u * (line % 4u);
  reg::modify(reg::syscfg().EXTICR[line / 4u], 0xFu << shift,
              static_cast<std::uint32_t>(pin.port) << shift);
  const std::uint32_t bit = 1u << line;
  const auto e = static_cast<std::uint8_t>(edge);
  reg::modify(reg::exti().RTSR, bit, (e & 1u) != 0 ? bit : 0u);
  reg::modify(reg::exti().FTSR, bit, (e & 2u) != 0 ? bit : 0u);
  reg::exti().PR = bit;
  reg::set_bits(reg::exti().IMR, bit);
}

}  // namespace vergence::board
