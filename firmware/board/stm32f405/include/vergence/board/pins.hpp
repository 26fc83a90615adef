// The head controller's wiring (STM32F405ZG, LQFP144). One table, read by the drivers and by
// docs/flashing.md's pin-out section. Axis order is vergence::fw::AxisId.
//
//   axis             encoder                      PWM (sign-magnitude)   direction  enable
//   0 pan            TIM2  PA15 / PB3   (AF1)     TIM1 CH1 PE9  (AF1)   PE0        PD0
//   1 elevation      TIM3  PB4  / PB5   (AF2)     TIM1 CH2 PE11 (AF1)   PE1        PD1
//   2 vergence_left  TIM4  PD12 / PD13  (AF2)     TIM1 CH3 PE13 (AF1)   PE2        PD2
//   3 vergence_right TIM5  PA0  / PA1   (AF2)     TIM1 CH4 PE14 (AF1)   PE3        PD3
//   4 steering       soft  PC0  / PC1   (EXTI)    TIM8 CH1 PC6  (AF3)   PE4        PD4
//   5 drive          soft  PC2  / PC3   (EXTI)    TIM8 CH2 PC7  (AF3)   PE5        PD5
//
//   limit switches   negative PF0..PF5, positive PF6..PF11 (normally closed to ground with
//                    pull-ups: an open switch or a broken wire reads high = active)
//   index pulses     PG0..PG5 (high = at index)
//   emergency stop   PG6 (normally closed to ground: high = stop)
//   camera trigger   PG8, rising edge, EXTI8
//   status/fault LED PG13 / PG14
//   USART1           PA9 TX / PA10 RX (AF7): headlink stream (debug link, PIL)
//   USART2           PA2 TX / PA3 RX (AF7): PIL plant channel (PIL build only)
//   CAN1             PB8 RX / PB9 TX (AF9)
//   USB OTG FS       PA11 DM / PA12 DP (AF10), VBUS not sensed
#pragma once

#include <array>
#include <cstdint>

#include "vergence/board/gpio.hpp"
#include "vergence/board/regs.hpp"

namespace vergence::board::pins {

inline constexpr std::size_t kAxes = 6;
inline constexpr std::size_t kHardwareEncoders = 4;

struct EncoderPins {
  std::uintptr_t timer;
  Pin a;
  Pin b;
  std::uint8_t af;
};
inline constexpr std::array<EncoderPins, kHardwareEncoders> kEncoders{{
    {reg::kTim2, {Port::a, 15}, {Port::b, 3}, 1},
    {reg::kTim3, {Port::b, 4}, {Port::b, 5}, 2},
    {reg::kTim4, {Port::d, 12}, {Port::d, 13}, 2},
    {reg::kTim5, {Port::a, 0}, {Port::a, 1}, 2},
}};
/// Software-decoded encoders (axes 4 and 5): A and B lines, EXTI lines = pin numbers 0..3.
inline constexpr std::array<std::array<Pin, 2>, 2> kSoftEncoders{{
    {{{Port::c, 0}, {Port::c, 1}}},
    {{{Port::c, 2}, {Port::c, 3}}},
}};

struct PwmPin {
  std::uintptr_t timer;
  unsigned channel;  // 0..3
  Pin pin;
  std::uint8_t af;
};
inline constexpr std::array<PwmPin, kAxes> kPwm{{
    {reg::kTim1, 0, {Port::e, 9}, 1},
    {reg::kTim1, 1, {Port::e, 11}, 1},
    {reg::kTim1, 2, {Port::e, 13}, 1},
    {reg::kTim1, 3, {Port::e, 14}, 1},
    {reg::kTim8, 0, {Port::c, 6}, 3},
    {reg::kTim8, 1, {Port::c, 7}, 3},
}};
inline constexpr std::uint32_t kPwmHz = 20'000;

inline constexpr Port kDirectionPort = Port::e;  // pins 0..5 = axes 0..5
inline constexpr Port kEnablePort = Port::d;     // pins 0..5 = axes 0..5
inline constexpr Port kLimitPort = Port::f;      // pins 0..5 negative, 6..11 positive
inline constexpr Port kIndexPort = Port::g;      // pins 0..5
inline constexpr Pin kEmergencyStop{Port::g, 6};
inline constexpr Pin kCameraTrigger{Port::g, 8};
inline constexpr Pin kStatusLed{Port::g, 13};
inline constexpr Pin kFaultLed{Port::g, 14};

inline constexpr Pin kUsart1Tx{Port::a, 9}, kUsart1Rx{Port::a, 10};
inline constexpr Pin kUsart2Tx{Port::a, 2}, kUsart2Rx{Port::a, 3};
inline constexpr Pin kCan1Rx{Port::b, 8}, kCan1Tx{Port::b, 9};

}  // namespace vergence::board::pins
