// Fuzzes the parameter-store loader: any bytes in the parameter sector must give a clean
// status (never a crash), and whatever it applies must satisfy the parameter table's ranges.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "vergence/fw/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vergence::fw;
  ControllerConfig cfg;
  const ParamLoadResult r = parse_param_store(std::span<const std::uint8_t>(data, size), cfg);
  if (r.fault() && r.reason[0] == '\0') std::abort();  // a refusal always says why
  for (std::size_t k = 0; k < ParamTable::count(); ++k) {
    const std::uint16_t id = ParamTable::id_at(k);
    const auto info = ParamTable::find(id);
    const double v = ParamTable::get(cfg, id)->as_double();
    if (!(v >= info->min && v <= info->max)) std::abort();
  }
  for (const AxisConfig& a : cfg.axes) {
    if (!(a.soft_min_rad < a.soft_max_rad)) std::abort();
  }
  return 0;
}
