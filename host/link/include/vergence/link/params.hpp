// Parameters of the head controller as a YAML document: `vergence head params dump|load`.
//   headlink_params: 1
//   node: {firmware: 1.2.3, boot_counter: 7, node_id: 10}
//   params:
//     1: {type: float32, value: 0.1, name: heartbeat_timeout_s}
//     264: {type: float32, value: 8, name: pan.max_velocity_rad_s}
// The names come from the parameter catalogue (headlink/params.hpp); an id it does not know is
// written without one. A key may be an id or a name; a `name` beside an id must be that id's.
// Loading validates the whole file (keys, types, value ranges) before sending anything, then
// sets each parameter; the node's own refusals are collected and reported by id and name.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "headlink/messages.hpp"
#include "vergence/link/client.hpp"

namespace vergence::link {

struct ParamEntry {
  headlink::ParamType type = headlink::ParamType::int32;
  std::uint32_t raw = 0;
};
using ParamSet = std::map<std::uint16_t, ParamEntry>;

// Reads every parameter id from 0 to max_id that the node knows.
ParamSet read_all_params(Client& client, std::uint16_t max_id);
// Reads every parameter of the catalogue (headlink/params.hpp) that the node knows.
ParamSet read_all_params(Client& client);
// The catalogue's name of a parameter ("pan.max_velocity_rad_s"), empty for an unknown id;
// "264 (pan.max_velocity_rad_s)", or "7" for an unknown one.
std::string param_name(std::uint16_t id);
std::string param_label(std::uint16_t id);
std::string params_to_yaml(const ParamSet& params, const headlink::Hello& node);
// Throws ClientError (Kind::invalid_file) naming `source`, the line, the key and what was
// expected.
ParamSet params_from_yaml(const std::string& text, const std::string& source);
// Sets each parameter; returns one line per refusal ("param 264 (pan.max_velocity_rad_s):
// above_max"), empty when all took.
std::vector<std::string> write_params(Client& client, const ParamSet& params);

// "264 float32 2.5 (pan.max_velocity_rad_s, rad/s)": id, type and value, then what the
// catalogue says the parameter is (nothing for an id it does not know).
std::string describe_param(std::uint16_t id, const headlink::ParamValue& value);

// "1.5" / "-20" / "true" for a typed raw value, and back (throws std::invalid_argument).
std::string format_param(const ParamEntry& entry);
std::uint32_t parse_param_value(headlink::ParamType type, const std::string& text);
headlink::ParamType parse_param_type(const std::string& text);

}  // namespace vergence::link
