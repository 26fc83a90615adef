// Fuzz target: any bytes given to the fault-schedule parser give either a list of faults or a
// ConfigError — never a crash, another exception or a sanitizer report. The flag parser gets
// the same bytes as one --fault argument.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vergence/emulator/faults.hpp"
#include "vergence/plant/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto faults = vergence::emulator::parse_faults_yaml(text, "fuzz.yaml");
    vergence::emulator::check_fault_targets(faults, {{"pan", {"min", "max"}}}, "fuzz.yaml");
  } catch (const vergence::plant::ConfigError&) {
  }
  try {
    static_cast<void>(vergence::emulator::parse_fault_flag(text));
  } catch (const vergence::plant::ConfigError&) {
  }
  return 0;
}
