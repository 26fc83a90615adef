// Fuzzes the scene parser (hil/world): any input must either load or throw WorldError.
#include "vergence/world/error.hpp"
#include "vergence/world/scene.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vergence::world::Scene s = vergence::world::parse_scene(text, "fuzz.yaml");
    for (const auto& m : s.movers)
      (void)m.faces_at(0.5);
  } catch (const vergence::world::WorldError&) {
  }
  return 0;
}
