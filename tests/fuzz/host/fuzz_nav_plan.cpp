// Fuzz target: any bytes given to the plan parser give either a plan that a Navigator accepts or
// a NavError — never a crash, a hang, another exception or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/nav/navigator.hpp"
#include "vergence/nav/plan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vergence::nav::Plan plan = vergence::nav::parse_plan(text, "fuzz.yaml");
    vergence::nav::Navigator nav(plan, vergence::nav::VehicleLimits{});
    const std::vector<vergence::nav::LandmarkEstimate> landmarks{{"bench_1", 0.7, 7.5}};
    static_cast<void>(nav.update({0.0, 0.0, 0.0}, landmarks));
  } catch (const vergence::nav::NavError&) {
  }
  return 0;
}
