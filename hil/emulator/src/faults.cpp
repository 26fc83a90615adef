#include "vergence/emulator/faults.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "vergence/plant/config.hpp"
#include "vergence/plant/read_file.hpp"

namespace vergence::emulator {

namespace {

using plant::ConfigError;

constexpr std::array<std::pair<FaultKind, const char*>, 12> kKinds = {{
    {FaultKind::frame_loss, "frame_loss"},
    {FaultKind::corruption, "corruption"},
    {FaultKind::delay, "delay"},
    {FaultKind::duplication, "duplication"},
    {FaultKind::reorder, "reorder"},
    {FaultKind::bus_off, "bus_off"},
    {FaultKind::host_silence, "host_silence"},
    {FaultKind::encoder_glitch, "encoder_glitch"},
    {FaultKind::encoder_dead, "encoder_dead"},
    {FaultKind::motor_jam, "motor_jam"},
    {FaultKind::limit_stuck, "limit_stuck"},
    {FaultKind::reset, "reset"},
}};

constexpr std::array<const char*, 12> kKeys = {"kind",        "start_s", "duration_s", "direction",
                                               "probability", "bits",    "delay_s",    "jitter_s",
                                               "axis",        "counts",  "switch",     "state"};

std::string kind_list() {
  std::string s;
  for (const auto& [k, name] : kKinds)
    s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

std::string key_list() {
  std::string s;
  for (const char* k : kKeys)
    s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

// A key/value source: either a YAML map or a parsed flag.
struct Field {
  std::string key;
  std::string value;
  int line = 0;
};

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc{} && ptr == end && std::isfinite(out);
}

bool parse_int(const std::string& text, std::int64_t& out) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  return ec == std::errc{} && ptr == end;
}

FaultSpec build(const std::vector<Field>& fields, const std::string& source,
                const std::string& path, int line) {
  FaultSpec f;
  bool have_kind = false;
  auto fail = [&](const Field& field, const std::string& expected) -> void {
    throw ConfigError(source, field.line, path + "." + field.key,
                      expected + ", got '" + field.value + "'");
  };
  auto number = [&](const Field& field, double min_value, double& out) {
    if (!parse_double(field.value, out) || out < min_value) {
      fail(field, "expected a number >= " + std::to_string(min_value));
    }
  };
  for (const Field& field : fields) {
    if (field.key == "kind") {
      have_kind = false;
      for (const auto& [k, name] : kKinds) {
        if (field.value == name) {
          f.kind = k;
          have_kind = true;
        }
      }
      if (!have_kind) fail(field, "expected one of " + kind_list());
    } else if (field.key == "start_s") {
      number(field, 0.0, f.start_s);
    } else if (field.key == "duration_s") {
      number(field, 0.0, f.duration_s);
    } else if (field.key == "direction") {
      if (field.value == "both") {
        f.direction = LinkDirection::both;
      } else if (field.value == "host_to_node") {
        f.direction = LinkDirection::host_to_node;
      } else if (field.value == "node_to_host") {
        f.direction = LinkDirection::node_to_host;
      } else {
        fail(field, "expected both, host_to_node or node_to_host");
      }
    } else if (field.key == "probability") {
      number(field, 0.0, f.probability);
      if (f.probability > 1.0) fail(field, "expected a probability in [0, 1]");
    } else if (field.key == "bits") {
      std::int64_t bits = 0;
      if (!parse_int(field.value, bits) || bits < 1 || bits > 64)
        fail(field, "expected an integer in [1, 64]");
      f.bits = static_cast<std::uint32_t>(bits);
    } else if (field.key == "delay_s") {
      number(field, 0.0, f.delay_s);
    } else if (field.key == "jitter_s") {
      number(field, 0.0, f.jitter_s);
    } else if (field.key == "axis") {
      if (field.value.empty()) fail(field, "expected an axis name");
      f.axis = field.value;
    } else if (field.key == "counts") {
      if (!parse_int(field.value, f.counts) || f.counts == 0 || std::abs(f.counts) > (1 << 24)) {
        fail(field, "expected a non-zero integer count");
      }
    } else if (field.key == "switch") {
      if (field.value.empty()) fail(field, "expected a limit switch name");
      f.limit_switch = field.value;
    } else if (field.key == "state") {
      if (field.value == "active") {
        f.stuck_active = true;
      } else if (field.value == "inactive") {
        f.stuck_active = false;
      } else {
        fail(field, "expected active or inactive");
      }
    } else {
      fail(field, "unknown key (expected one of: " + key_list() + ")");
    }
  }
  if (!have_kind)
    throw ConfigError(source, line, path + ".kind", "missing; expected one of " + kind_list());
  const bool axis_fault = f.kind == FaultKind::encoder_glitch ||
                          f.kind == FaultKind::encoder_dead || f.kind == FaultKind::motor_jam ||
                          f.kind == FaultKind::limit_stuck;
  if (axis_fault && f.axis.empty()) {
    throw ConfigError(source, line, path + ".axis",
                      std::string("missing; a ") + to_string(f.kind) + " fault needs the axis");
  }
  if (f.kind == FaultKind::limit_stuck && f.limit_switch.empty()) {
    throw ConfigError(source, line, path + ".switch", "missing; limit_stuck needs the switch name");
  }
  if (f.kind == FaultKind::delay && f.delay_s == 0.0 && f.jitter_s == 0.0) {
    throw ConfigError(source, line, path + ".delay_s",
                      "expected delay_s or jitter_s > 0 for a delay");
  }
  return f;
}

}  // namespace

const char* to_string(FaultKind kind) {
  for (const auto& [k, name] : kKinds) {
    if (k == kind) return name;
  }
  return "unknown";
}

std::vector<FaultSpec> parse_faults_yaml(std::string_view yaml_text, std::string_view source_name) {
  const std::string source(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, e.mark.is_null() ? 0 : e.mark.line + 1, "",
                      "not valid YAML: " + e.msg);
  }
  YAML::Node list = root;
  if (root.IsMap()) {
    for (const auto& entry : root) {
      if (!entry.first.IsScalar() || entry.first.Scalar() != "faults") {
        throw ConfigError(source, entry.first.Mark().line + 1,
                          entry.first.IsScalar() ? entry.first.Scalar() : "",
                          "unknown key (expected 'faults')");
      }
    }
    list = root["faults"];
  }
  std::vector<FaultSpec> out;
  if (!list.IsDefined() || list.IsNull()) return out;
  if (!list.IsSequence()) {
    throw ConfigError(source, list.Mark().line + 1, "faults", "expected a list of faults");
  }
  std::size_t i = 0;
  for (const auto& item : list) {
    const std::string path = "faults[" + std::to_string(i++) + "]";
    if (!item.IsMap()) throw ConfigError(source, item.Mark().line + 1, path, "expected a map");
    std::vector<Field> fields;
    for (const auto& entry : item) {
      if (!entry.first.IsScalar() || !entry.second.IsScalar()) {
        throw ConfigError(source, entry.first.Mark().line + 1, path,
                          "expected scalar keys and values");
      }
      fields.push_back({entry.first.Scalar(), entry.second.Scalar(), entry.first.Mark().line + 1});
    }
    out.push_back(build(fields, source, path, item.Mark().line + 1));
  }
  return out;
}

std::vector<FaultSpec> load_faults_yaml(const std::filesystem::path& path) {
  const plant::FileText file = plant::read_file_bounded(path, plant::kMaxYamlFileBytes);
  if (!file.ok) throw ConfigError(path.string(), 0, "", "the fault schedule " + file.error);
  return parse_faults_yaml(file.text, path.string());
}

FaultSpec parse_fault_flag(std::string_view text) {
  std::vector<Field> fields;
  std::size_t pos = 0;
  bool first = true;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item(text.substr(pos, comma - pos));
    if (first) {
      fields.push_back({"kind", item, 0});
      first = false;
    } else {
      const auto eq = item.find('=');
      if (eq == std::string::npos) {
        throw ConfigError("--fault", 0, std::string(text),
                          "expected key=value, got '" + item + "'");
      }
      fields.push_back({item.substr(0, eq), item.substr(eq + 1), 0});
    }
    pos = comma + 1;
  }
  return build(fields, "--fault", "fault", 0);
}

void check_fault_targets(const std::vector<FaultSpec>& faults, const std::vector<AxisNames>& axes,
                         std::string_view source_name) {
  std::size_t i = 0;
  for (const FaultSpec& f : faults) {
    const std::string path = "faults[" + std::to_string(i++) + "]";
    if (f.axis.empty()) continue;
    const AxisNames* found = nullptr;
    std::string names;
    for (const auto& a : axes) {
      names += (names.empty() ? "" : ", ") + a.axis;
      if (a.axis == f.axis) found = &a;
    }
    if (!found) {
      throw ConfigError(std::string(source_name), 0, path + ".axis",
                        "expected an axis of the robot (" + names + "), got '" + f.axis + "'");
    }
    if (f.kind == FaultKind::limit_stuck) {
      bool ok = false;
      std::string list;
      for (const auto& s : found->switches) {
        ok = ok || s == f.limit_switch;
        list += (list.empty() ? "" : ", ") + s;
      }
      if (!ok) {
        throw ConfigError(std::string(source_name), 0, path + ".switch",
                          "expected a limit switch of axis " + f.axis + " (" + list + "), got '" +
                              f.limit_switch + "'");
      }
    }
  }
}

std::string fault_help() {
  return R"(Faults (--fault KIND,key=value,... or a YAML list under 'faults:' given with --faults FILE):
  every fault: start_s (default 0), duration_s (default: the rest of the run)
  link faults, with direction=both|host_to_node|node_to_host (default both):
    frame_loss    probability=P          drop each frame with probability P
    corruption    probability=P bits=N   flip N random bits in a frame with probability P
                                         (the receiver's CRC check rejects and counts it)
    delay         delay_s=D jitter_s=J   deliver each frame D + U(0, J) seconds later
    duplication   probability=P          deliver a frame twice
    reorder       probability=P          hold a frame back behind the next one
    bus_off                              nothing is delivered; the node's sends fail
    host_silence                         the host's frames stop arriving (watchdog test)
  plant faults, with axis=NAME:
    encoder_glitch counts=N              the encoder counter jumps by N counts (at start_s)
    encoder_dead                         the encoder counter freezes
    motor_jam                            the load seizes, the motor stalls
    limit_stuck   switch=NAME state=active|inactive
                                         a limit switch reads stuck
  reset                                  power cycle of the head controller at start_s
Examples: --fault frame_loss,probability=0.05,direction=node_to_host
          --fault motor_jam,axis=pan,start_s=2,duration_s=1   --fault reset,start_s=5
)";
}

}  // namespace vergence::emulator
