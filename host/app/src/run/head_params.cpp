#include "vergence/app/run/head_params.hpp"

#include "vergence/fw/params.hpp"

namespace vergence::app {

std::optional<std::uint16_t> head_param_id(std::string_view axis, std::string_view name) {
  for (std::size_t k = 0; k < fw::ParamTable::count(); ++k) {
    const auto info = fw::ParamTable::find(fw::ParamTable::id_at(k));
    if (info && info->axis && std::string_view{info->axis} == axis &&
        std::string_view{info->name} == name)
      return info->id;
  }
  return std::nullopt;
}

}  // namespace vergence::app
