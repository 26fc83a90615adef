#include "vergence/active/landmark_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "vergence/common/read_file.hpp"

namespace vergence::active {
namespace {

// The file and the key path, for the errors ("FILE:LINE: key 'K': expected ...", as the world
// loader words them).
struct Reader {
  const std::string& source;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& expected) const {
    std::string where = source;
    if (n.IsDefined() && !n.Mark().is_null()) where += ":" + std::to_string(n.Mark().line + 1);
    throw ActiveError{where + ": key '" + key + "': expected " + expected};
  }

  double number(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsDefined() || !n.IsScalar() || !YAML::convert<double>::decode(n, v) ||
        !std::isfinite(v))
      fail(n, key, "a number");
    return v;
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined() || !n.IsScalar() || n.Scalar().empty()) fail(n, key, "a non-empty string");
    return n.Scalar();
  }

  slam::Vec3 position(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined() || !n.IsSequence() || n.size() != 3)
      fail(n, key, "a sequence of 3 numbers [x, y, z] in metres");
    slam::Vec3 p;
    for (std::size_t i = 0; i < 3; ++i)
      p[static_cast<Eigen::Index>(i)] = number(n[i], key + "[" + std::to_string(i) + "]");
    return p;
  }

  Landmark entry(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(n, key, "a mapping {label, position, kind, radius_m}");
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string{};
      if (k != "label" && k != "position" && k != "kind" && k != "radius_m")
        fail(kv.first, key + "." + k, "one of the keys kind, label, position, radius_m");
    }
    // A missing key has no line of its own: the entry's is named.
    if (!n["label"].IsDefined()) fail(n, key + ".label", "a label (the entry has none)");
    if (!n["position"].IsDefined())
      fail(n, key + ".position", "a position [x, y, z] in metres (the entry has none)");
    Landmark l;
    l.label = text(n["label"], key + ".label");
    l.position = position(n["position"], key + ".position");
    if (const YAML::Node kind = n["kind"]; kind.IsDefined() && !kind.IsNull()) {
      const std::string k = text(kind, key + ".kind");
      if (k != "known" && k != "obstacle") fail(kind, key + ".kind", "known or obstacle");
    }
    if (const YAML::Node r = n["radius_m"]; r.IsDefined() && !r.IsNull()) {
      if (number(r, key + ".radius_m") < 0.0) fail(r, key + ".radius_m", "a radius >= 0");
    }
    return l;
  }
};

}  // namespace

std::vector<Landmark> parse_landmarks(const std::string& yaml_text, const std::string& source) {
  const Reader r{source};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ActiveError{source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" +
                      e.msg + ")"};
  }
  std::vector<Landmark> out;
  try {
    if (!root.IsMap()) r.fail(root, "(top level)", "a mapping with a landmarks: list");
    const YAML::Node list = root["landmarks"];
    if (!list.IsDefined() || list.IsNull()) return out;
    if (!list.IsSequence()) r.fail(list, "landmarks", "a sequence of {label, position}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string key = "landmarks[" + std::to_string(i) + "]";
      Landmark l = r.entry(list[i], key);
      if (std::any_of(out.begin(), out.end(),
                      [&](const Landmark& o) { return o.label == l.label; }))
        r.fail(list[i]["label"], key + ".label", "a unique label ('" + l.label + "' is taken)");
      out.push_back(std::move(l));
    }
  } catch (const YAML::Exception& e) {
    // Whatever yaml-cpp throws past the checks above (a malformed node deep inside) still names
    // the file.
    throw ActiveError{source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg};
  }
  return out;
}

std::vector<Landmark> load_landmarks(const std::filesystem::path& file) {
  const common::FileText f = common::read_file_bounded(file, common::kMaxYamlFileBytes);
  if (!f.ok) throw ActiveError{file.string() + ": " + f.error};
  return parse_landmarks(f.text, file.string());
}

}  // namespace vergence::active
