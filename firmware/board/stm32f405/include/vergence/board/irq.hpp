// Interrupt numbers (RM0090 table 61) and the NVIC helpers the drivers use.
#pragma once

#include <cstdint>

#include "vergence/board/regs.hpp"

namespace vergence::board {

enum class Irq : std::uint8_t {
  flash = 4,
  exti0 = 6,
  exti1 = 7,
  exti2 = 8,
  exti3 = 9,
  exti4 = 10,
  can1_tx = 19,
  can1_rx0 = 20,
  can1_rx1 = 21,
  can1_sce = 22,
  exti9_5 = 23,
  usart1 = 37,
  usart2 = 38,
  usart3 = 39,
  exti15_10 = 40,
  otg_fs = 67,
};

inline constexpr unsigned kIrqCount = 82;
inline constexpr unsigned kPriorityBits = 4;  // STM32F4 implements 4 priority bits

/// Priorities, 0 = most urgent. The servo tick preempts everything else; communication
/// handlers only move bytes and never run long.
namespace priority {
inline constexpr std::uint8_t kServoTick = 1;
inline constexpr std::uint8_t kPlantLink = 1;  // PIL variant: the plant frame drives the tick
inline constexpr std::uint8_t kEncoderEdges = 2;
inline constexpr std::uint8_t kCameraTrigger = 2;
inline constexpr std::uint8_t kCan = 5;
inline constexpr std::uint8_t kUsb = 6;
inline constexpr std::uint8_t kUsart = 6;
}  // namespace priority

inline void irq_enable(Irq irq, std::uint8_t prio) {
  const auto n = static_cast<unsigned>(irq);
  reg::nvic().IPR[n] = static_cast<std::uint8_t>(prio << (8 - kPriorityBits));
  reg::nvic().ISER[n / 32] = 1u << (n % 32);
}

inline void irq_disable(Irq irq) {
  const auto n = static_cast<unsigned>(irq);
  reg::nvic().ICER[n / 32] = 1u << (n % 32);
  asm volatile("dsb\n isb" ::: "memory");
}

inline void set_systick_priority(std::uint8_t prio) {
  reg::scb().SHPR[11] = static_cast<std::uint8_t>(prio << (8 - kPriorityBits));
}

/// Masks every maskable interrupt for its lifetime and restores the previous PRIMASK.
class CriticalSection {
 public:
  CriticalSection() {
    asm volatile("mrs %0, primask" : "=r"(primask_));
    asm volatile("cpsid i" ::: "memory");
  }
  ~CriticalSection() { asm volatile("msr primask, %0" ::"r"(primask_) : "memory"); }
  CriticalSection(const CriticalSection&) = delete;
  CriticalSection& operator=(const CriticalSection&) = delete;

 private:
  std::uint32_t primask_ = 0;
};

inline void wait_for_interrupt() {
  asm volatile("wfi");
}

}  // namespace vergence::board
