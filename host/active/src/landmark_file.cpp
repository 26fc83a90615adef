#include "vergence/active/landmark_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstddef>

#include "vergence/common/read_file.hpp"
#include "vergence/common/yaml_reader.hpp"

namespace vergence::active {
namespace {

using common::yaml::Range;
using common::yaml::Reader;

// A world file nests its textures, planes and movers a few levels deep; this bounds a hostile
// one before yaml-cpp's recursive parser sees it.
constexpr int kMaxDepth = 16;

void throw_active_error(const common::yaml::Problem& p) {
  throw ActiveError{p.message()};
}

// "a list of 2", "a map", "'x'": what was found where a position was expected.
std::string shown_list(const YAML::Node& n) {
  return n.IsDefined() && n.IsSequence() ? "a list of " + std::to_string(n.size())
                                         : Reader::shown(n);
}

slam::Vec3 position(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsDefined() || !n.IsSequence() || n.size() != 3)
    r.fail(n, key, "expected a list of 3 numbers [x, y, z] in metres, got " + shown_list(n));
  slam::Vec3 p;
  for (std::size_t i = 0; i < 3; ++i)
    p[static_cast<Eigen::Index>(i)] = r.number(n[i], Reader::index(key, i), Range::any());
  return p;
}

Landmark entry(const Reader& r, const YAML::Node& n, const std::string& key) {
  r.expect_map(n, key, "a mapping {label, position, kind, radius_m}");
  r.expect_keys(n, key, {"label", "position", "kind", "radius_m"});
  // A missing key has no line of its own: the entry's is named.
  const YAML::Node label = n["label"];
  if (!label.IsDefined()) r.fail(n, Reader::join(key, "label"), "expected a label, got nothing");
  const YAML::Node at = n["position"];
  if (!at.IsDefined())
    r.fail(n, Reader::join(key, "position"),
           "expected a position [x, y, z] in metres, got nothing");
  Landmark l;
  l.label = r.text(label, Reader::join(key, "label"));
  l.position = position(r, at, Reader::join(key, "position"));
  // kind and radius_m are checked, not kept: what is an obstacle is the scenario's to say.
  if (const YAML::Node kind = n["kind"]; kind.IsDefined() && !kind.IsNull())
    static_cast<void>(
        r.choice<int>(kind, Reader::join(key, "kind"), {{"known", 0}, {"obstacle", 1}}));
  if (const YAML::Node radius = n["radius_m"]; radius.IsDefined() && !radius.IsNull())
    static_cast<void>(r.number(radius, Reader::join(key, "radius_m"), Range::at_least(0.0)));
  return l;
}

std::vector<Landmark> read_landmarks(const Reader& r, const YAML::Node& root) {
  std::vector<Landmark> out;
  if (!root.IsMap())
    r.fail(root, "", "expected a mapping with a landmarks: list, got " + Reader::shown(root));
  const YAML::Node list = root["landmarks"];
  if (!list.IsDefined() || list.IsNull()) return out;
  if (!list.IsSequence())
    r.fail(list, "landmarks", "expected a list of {label, position}, got " + Reader::shown(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = Reader::index("landmarks", i);
    Landmark l = entry(r, list[i], key);
    const auto taken =
        std::find_if(out.begin(), out.end(), [&](const Landmark& o) { return o.label == l.label; });
    if (taken != out.end())
      r.fail(list[i]["label"], key + ".label",
             "expected a unique label, got '" + l.label + "', which landmarks[" +
                 std::to_string(taken - out.begin()) + "] has");
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace

std::vector<Landmark> parse_landmarks(const std::string& yaml_text, const std::string& source) {
  const Reader r{source, throw_active_error};
  const YAML::Node root =
      r.load(yaml_text, common::kMaxYamlFileBytes, kMaxDepth, "a world file with landmarks:");
  try {
    return read_landmarks(r, root);
  } catch (const YAML::Exception& e) {
    // Whatever yaml-cpp throws past the checks (a malformed node deep inside) still names the
    // file and the line.
    r.fail_at(e.mark.is_null() ? 0 : e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
}

std::vector<Landmark> load_landmarks(const std::filesystem::path& file) {
  const common::FileText f = common::read_file_bounded(file, common::kMaxYamlFileBytes);
  if (!f.ok) throw ActiveError{file.string() + ": " + f.error};
  return parse_landmarks(f.text, file.string());
}

}  // namespace vergence::active
