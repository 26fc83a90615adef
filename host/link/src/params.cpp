#include "vergence/link/params.hpp"

#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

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

std::string describe_param(std::uint16_t id, const headlink::ParamValue& value) {
  std::string what;
  if (const auto p = headlink::find_param(id)) {
    what = " (" + std::string{p->name().view()};
    if (!p->spec->unit.empty()) what += ", " + std::string{p->spec->unit};
    what += ")";
  }
  // An unknown type by its number (a newer node's), as `vergence head` has always shown it.
  const auto t = static_cast<std::size_t>(value.type);
  const auto& types = headlink::EnumTraits<headlink::ParamType>::kNames;
  const std::string type = t < types.size() ? std::string{types[t]} : std::to_string(t);
  return std::to_string(id) + " " + type + " " + format_param({value.type, value.raw}) + what;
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

namespace {

void throw_file_error(const common::yaml::Problem& p) {
  throw ClientError(ClientError::Kind::invalid_file, p.message());
}

}  // namespace

ParamSet params_from_yaml(const std::string& text, const std::string& source) {
  using common::yaml::Reader;
  const Reader r{source, throw_file_error};
  const YAML::Node root = r.load(text, common::kMaxYamlFileBytes, 8,
                                 "a parameter file with `headlink_params: 1` (as written by "
                                 "`vergence head params dump`)");
  if (!root.IsMap() || !root["headlink_params"])
    r.fail(root, "",
           "expected a parameter file with `headlink_params: 1` (as written by `vergence head "
           "params dump`)");
  r.expect_keys(root, "", {"headlink_params", "node", "params"});
  if (const YAML::Node version = root["headlink_params"];
      !version.IsScalar() || version.Scalar() != "1")
    r.fail(version, "headlink_params",
           "this host reads version 1, the file is " + Reader::shown(version));
  const YAML::Node list = root["params"];
  r.expect_map(list, "params", "a mapping id or name → {type, value}");
  ParamSet params;
  for (const auto& kv : list) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string{};
    const std::string where = Reader::join("params", key);
    unsigned long id = 0;
    if (const auto named = headlink::find_param(std::string_view{key})) {
      id = named->id;
    } else {
      try {
        std::size_t used = 0;
        id = std::stoul(key, &used);
        if (used != key.size() || id >= headlink::kAllParams) throw std::out_of_range{"id"};
      } catch (const std::exception&) {
        r.fail(kv.first, where,
               "expected a parameter id from 0 to 65534 or a parameter name "
               "(`vergence head params dump` writes both), got " +
                   Reader::shown(kv.first));
      }
    }
    const YAML::Node entry = kv.second;
    r.expect_map(entry, where, "{type: ..., value: ...}");
    r.expect_keys(entry, where, {"type", "value", "name"});
    if (const YAML::Node name = entry["name"]) {
      const std::string expected = param_name(static_cast<std::uint16_t>(id));
      const std::string given = r.text(name, where + ".name");
      if (given != expected)
        r.fail(
            name, where + ".name",
            "'" + given + "' is not the name of parameter " + std::to_string(id) +
                (expected.empty() ? " (this host knows no name for it)" : " ('" + expected + "')"));
    }
    const YAML::Node type = entry["type"], value = entry["value"];
    try {
      const auto t = parse_param_type(r.text(type, where + ".type"));
      if (!value.IsDefined() || !value.IsScalar())
        r.fail(value.IsDefined() ? value : entry, where + ".value",
               "expected a " + std::string{type_name(t)} + " value, got " + Reader::shown(value));
      params[static_cast<std::uint16_t>(id)] = {t, parse_param_value(t, value.Scalar())};
    } catch (const std::invalid_argument& e) {
      r.fail(value.IsDefined() ? value : entry, where, e.what());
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
