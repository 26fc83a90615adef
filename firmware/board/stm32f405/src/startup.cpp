// Start-up for the STM32F405 (Cortex-M4F): the vector table, built at compile time into flash,
// and the reset handler (FPU on, .data copied, .bss zeroed, constructors, main). Shared by the
// application and the bootloader; each links its own handlers over the weak defaults.
#include <cstdint>

#include "vergence/board/irq.hpp"
#include "vergence/board/regs.hpp"
#include "vergence/board/system.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
// The image's main(). C++ forbids calling main by name, so it is declared under another name
// with main's symbol.
int image_main() __asm__("main");

[[noreturn]] void Reset_Handler();
void Fault_Handler();

// Handlers an image may define; the rest of the table points at Fault_Handler.
#define VERGENCE_WEAK_FAULT __attribute__((weak, alias("Fault_Handler")))
void NMI_Handler() VERGENCE_WEAK_FAULT;
void HardFault_Handler() VERGENCE_WEAK_FAULT;
void MemManage_Handler() VERGENCE_WEAK_FAULT;
void BusFault_Handler() VERGENCE_WEAK_FAULT;
void UsageFault_Handler() VERGENCE_WEAK_FAULT;
void SVC_Handler() VERGENCE_WEAK_FAULT;
void DebugMon_Handler() VERGENCE_WEAK_FAULT;
void PendSV_Handler() VERGENCE_WEAK_FAULT;
void SysTick_Handler() VERGENCE_WEAK_FAULT;
void EXTI0_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI1_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI2_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI3_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI4_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI9_5_IRQHandler() VERGENCE_WEAK_FAULT;
void EXTI15_10_IRQHandler() VERGENCE_WEAK_FAULT;
void CAN1_TX_IRQHandler() VERGENCE_WEAK_FAULT;
void CAN1_RX0_IRQHandler() VERGENCE_WEAK_FAULT;
void CAN1_RX1_IRQHandler() VERGENCE_WEAK_FAULT;
void CAN1_SCE_IRQHandler() VERGENCE_WEAK_FAULT;
void USART1_IRQHandler() VERGENCE_WEAK_FAULT;
void USART2_IRQHandler() VERGENCE_WEAK_FAULT;
void USART3_IRQHandler() VERGENCE_WEAK_FAULT;
void OTG_FS_IRQHandler() VERGENCE_WEAK_FAULT;
#undef VERGENCE_WEAK_FAULT
}

namespace {

using Handler = void (*)();

struct VectorTable {
  std::uint32_t* initial_sp;
  Handler exceptions[15];  // Reset .. SysTick (PM0214 §2.3.4)
  Handler irqs[vergence::board::kIrqCount];
};
static_assert(sizeof(VectorTable) == 4 * (16 + vergence::board::kIrqCount));

constexpr VectorTable make_vector_table() {
  using vergence::board::Irq;
  VectorTable t{&_estack,
                {Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,
                 UsageFault_Handler, nullptr, nullptr, nullptr, nullptr, SVC_Handler,
                 DebugMon_Handler, nullptr, PendSV_Handler, SysTick_Handler},
                {}};
  for (auto& h : t.irqs)
    h = Fault_Handler;
  auto set = [&t](Irq irq, Handler h) { t.irqs[static_cast<unsigned>(irq)] = h; };
  set(Irq::exti0, EXTI0_IRQHandler);
  set(Irq::exti1, EXTI1_IRQHandler);
  set(Irq::exti2, EXTI2_IRQHandler);
  set(Irq::exti3, EXTI3_IRQHandler);
  set(Irq::exti4, EXTI4_IRQHandler);
  set(Irq::exti9_5, EXTI9_5_IRQHandler);
  set(Irq::exti15_10, EXTI15_10_IRQHandler);
  set(Irq::can1_tx, CAN1_TX_IRQHandler);
  set(Irq::can1_rx0, CAN1_RX0_IRQHandler);
  set(Irq::can1_rx1, CAN1_RX1_IRQHandler);
  set(Irq::can1_sce, CAN1_SCE_IRQHandler);
  set(Irq::usart1, USART1_IRQHandler);
  set(Irq::usart2, USART2_IRQHandler);
  set(Irq::usart3, USART3_IRQHandler);
  set(Irq::otg_fs, OTG_FS_IRQHandler);
  return t;
}

}  // namespace

[[gnu::section(".isr_vector"), gnu::used]] constinit const VectorTable g_vector_table =
    make_vector_table();

extern "C" void Reset_Handler() {
  // The FPU first: the compiler may use it anywhere (-mfloat-abi=hard). CP10/CP11 full access.
  vergence::board::reg::set_bits(vergence::board::reg::cpacr(), 0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;)
    *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;)
    *dst++ = 0;
  for (auto* ctor = __init_array_start; ctor < __init_array_end; ++ctor)
    (*ctor)();
  image_main();
  Fault_Handler();
  for (;;) {
  }
}

// Any fault or unexpected interrupt: power stages off first, then a clean reset. A stuck loop
// here would leave the motors driven; a reset brings the controller back to a known state.
extern "C" void Fault_Handler() {
  vergence::board::outputs_safe_state();
  vergence::board::system_reset();  // [[noreturn]]
}
