// Parameters of the head controller by name, for the RobotPorts of `vergence run`: the id of an
// axis parameter in the catalogue (headlink/params.hpp: "pan" + "max_velocity_rad_s" → 0x0108),
// so that the simulation and a real robot read and write the head's planner limits the same way.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace vergence::robot {

// The id of the parameter `name` of the axis `axis` ("pan", "elevation", "vergence_left",
// "vergence_right", "steering", "drive"), or nullopt if the catalogue has no such parameter.
std::optional<std::uint16_t> head_param_id(std::string_view axis, std::string_view name);
// The id of the node parameter `name` ("wheelbase_m"), or nullopt.
std::optional<std::uint16_t> node_param_id(std::string_view name);

}  // namespace vergence::robot
