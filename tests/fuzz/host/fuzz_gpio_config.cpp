// Fuzz target: any bytes given to the robot file's gpio reader give either a GPIO configuration
// or a GpioError — never a crash, a hang, another exception or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "vergence/gpio/lines.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vergence::gpio::GpioConfig c = vergence::gpio::parse_gpio_text(text, "fuzz.yaml");
    if (c.head_boot0 && !c.head_reset) __builtin_trap();  // refused by the reader
  } catch (const vergence::gpio::GpioError&) {
  }
  return 0;
}
