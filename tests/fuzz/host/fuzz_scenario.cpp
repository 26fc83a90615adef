// libFuzzer target: the scenario files of `vergence run` (scenario::parse_scenario). Any input must
// either parse or be refused with a ScenarioError; anything else escaping is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "vergence/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)vergence::scenario::parse_scenario(text, "/fuzz/scenarios/input.yaml");
  } catch (const vergence::scenario::ScenarioError&) {
  }
  return 0;
}
