#include "vergence/robot/head_params.hpp"

#include <string>

#include "headlink/params.hpp"

namespace vergence::robot {

std::optional<std::uint16_t> head_param_id(std::string_view axis, std::string_view name) {
  const std::string full = std::string{axis} + "." + std::string{name};
  const auto p = headlink::find_param(std::string_view{full});
  if (!p || !p->axis) return std::nullopt;
  return p->id;
}

std::optional<std::uint16_t> node_param_id(std::string_view name) {
  const auto p = headlink::find_param(name);
  if (!p || p->axis) return std::nullopt;
  return p->id;
}

}  // namespace vergence::robot
