#include "vergence/link/params.hpp"

#include <yaml-cpp/yaml.h>

#include <bit>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "headlink/params.hpp"

namespace vergence::link {
namespace {

const char* type_name(headlink::ParamType t) {
  const auto i = static_cast<std::size_t>(t);
  const auto& names = headlink::EnumTraits<headlink::ParamType>::kNames;
  return i < names.size() ? names[i].data() : "?";
}

}  // namespace

std::string param_name(std::uint16_t id) {
  const auto p = headlink::find_param(id);
  return p ? std::string{p->name().view()} : std::string{};
}

std::string param_label(std::uint16_t id) {
  const std::string name = param_name(id);
  return std::to_string(id) + (name.empty() ? "" : " (" + name + ")");
}

headlink::ParamType parse_param_type(const std::string& text) {
  const auto& names = headlink::EnumTraits<headlink::ParamType>::kNames;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == text) return static_cast<headlink::ParamType>(i);
  throw std::invalid_argument{"unknown parameter type '" + text +
                              "' (expected boolean, int32, uint32 or float32)"};
}

std::uint32_t parse_param_value(headlink::ParamType type, const std::string& text) {
  std::size_t used = 0;
  try {
    switch (type) {
      case headlink::ParamType::boolean:
        if (text == "true" || text == "1") return 1;
        if (text == "false" || text == "0") return 0;
        break;
      case headlink::ParamType::int32: {
        const long long v = std::stoll(text, &used, 0);
        if (used == text.size() && v >= std::numeric_limits<std::int32_t>::min() &&
            v <= std::numeric_limits<std::int32_t>::max())
          return static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
        break;
      }
      case headlink::ParamType::uint32: {
        if (!text.empty() && text[0] == '-') break;
        const unsigned long long v = std::stoull(text, &used, 0);
        if (used == text.size() && v <= std::numeric_limits<std::uint32_t>::max())
          return static_cast<std::uint32_t>(v);
        break;
      }
      case headlink::ParamType::float32: {
        const float v = std::stof(text, &used);
        if (used == text.size() && std::isfinite(v)) return std::bit_cast<std::uint32_t>(v);
        break;
      }
    }
  } catch (const std::exception&) {
  }
  throw std::invalid_argument{"'" + text + "' is not a valid " + type_name(type) + " value"};
}

std::string format_param(const ParamEntry& e) {
  switch (e.type) {
    case headlink::ParamType::boolean:
      return e.raw != 0 ? "true" : "false";
    case headlink::ParamType::int32:
      return std::to_string(static_cast<std::int32_t>(e.raw));
    case headlink::ParamType::uint32:
      return std::to_string(e.raw);
    case headlink::ParamType::float32: {
      std::ostringstream s;
      s.precision(9);
      s << std::bit_cast<float>(e.raw);
      return s.str();
    }
  }
  return std::to_string(e.raw);
}

ParamSet read_all_params(Client& client, std::uint16_t max_id) {
  ParamSet params;
  for (std::uint32_t id = 0; id <= max_id; ++id) {
    try {
      const auto v = client.param_get(static_cast<std::uint16_t>(id));
      params[static_cast<std::uint16_t>(id)] = {v.type, v.raw};
    } catch (const ClientError& e) {
      if (e.kind() != ClientError::Kind::refused) throw;  // unknown ids are simply absent
    }
  }
  return params;
}

ParamSet read_all_params(Client& client) {
  ParamSet params;
  for (std::size_t k = 0; k < headlink::kParamCount; ++k) {
    const std::uint16_t id = headlink::param_at(k).id;
    try {
      const auto v = client.param_get(id);
      params[id] = {v.type, v.raw};
    } catch (const ClientError& e) {
      if (e.kind() != ClientError::Kind::refused) throw;  // an older node may lack some
    }
  }
  return params;
}

std::string params_to_yaml(const ParamSet& params, const headlink::Hello& node) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "headlink_params" << YAML::Value << 1;
  out << YAML::Key << "node" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "firmware" << YAML::Value
      << std::to_string(node.firmware_major) + "." + std::to_string(node.firmware_minor) + "." +
             std::to_string(node.firmware_patch);
  out << YAML::Key << "node_id" << YAML::Value << static_cast<int>(node.node_id);
  out << YAML::Key << "boot_counter" << YAML::Value << node.boot_counter << YAML::EndMap;
  out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& [id, e] : params) {
    out << YAML::Key << id << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value << type_name(e.type);
    out << YAML::Key << "value" << YAML::Value << format_param(e);
    if (const std::string name = param_name(id); !name.empty())
      out << YAML::Key << "name" << YAML::Value << name;
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string{out.c_str()} + "\n";
}

ParamSet params_from_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error{source + ": not valid YAML: " + e.what()};
  }
  if (!root.IsMap() || !root["headlink_params"])
    throw std::runtime_error{source +
                             ": expected a parameter file with `headlink_params: 1` "
                             "(as written by `vergence head params dump`)"};
  if (root["headlink_params"].as<std::string>() != "1")
    throw std::runtime_error{source + ": headlink_params: this host reads version 1, the file is " +
                             root["headlink_params"].as<std::string>()};
  const auto list = root["params"];
  if (!list || !list.IsMap())
    throw std::runtime_error{source + ": params: expected a mapping id or name → {type, value}"};
  ParamSet params;
  for (const auto& kv : list) {
    const auto key = kv.first.as<std::string>();
    const std::string where = source + ": params." + key;
    unsigned long id = 0;
    if (const auto named = headlink::find_param(std::string_view{key})) {
      id = named->id;
    } else {
      try {
        std::size_t used = 0;
        id = std::stoul(key, &used);
        if (used != key.size() || id >= headlink::kAllParams) throw std::out_of_range{"id"};
      } catch (const std::exception&) {
        throw std::runtime_error{where +
                                 ": expected a parameter id from 0 to 65534 or a parameter name "
                                 "(`vergence head params dump` writes both)"};
      }
    }
    if (!kv.second.IsMap() || !kv.second["type"] || !kv.second["value"])
      throw std::runtime_error{where + ": expected {type: ..., value: ...}"};
    if (const auto name = kv.second["name"]) {
      const std::string expected = param_name(static_cast<std::uint16_t>(id));
      if (name.as<std::string>() != expected)
        throw std::runtime_error{
            where + ": name: '" + name.as<std::string>() + "' is not the name of parameter " +
            std::to_string(id) +
            (expected.empty() ? " (this host knows no name for it)" : " ('" + expected + "')")};
    }
    try {
      const auto type = parse_param_type(kv.second["type"].as<std::string>());
      params[static_cast<std::uint16_t>(id)] = {
          type, parse_param_value(type, kv.second["value"].as<std::string>())};
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error{where + ": " + e.what()};
    }
  }
  return params;
}

std::vector<std::string> write_params(Client& client, const ParamSet& params) {
  std::vector<std::string> refusals;
  for (const auto& [id, e] : params) {
    try {
      client.param_set(id, e.type, e.raw);
    } catch (const ClientError& error) {
      if (error.kind() != ClientError::Kind::refused) throw;
      refusals.push_back("param " + param_label(id) + ": " + error.what());
    }
  }
  return refusals;
}

}  // namespace vergence::link
