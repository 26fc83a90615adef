// The prior-knowledge file of §VII: the labelled landmarks (label and 3D position in W) that
// known_landmarks, prior_landmarks, obstacles and the script refer to. It is the `landmarks:`
// section of a world file (config/worlds/*.yaml, schema in docs/vision.md) — the same keys hil's
// scene loader reads — so a real robot reads its surveyed landmarks without hil:
//
//   landmarks:
//     - {label: target_a, position: [0.75, 1.5, 5.0], kind: known}
//     - {label: bench_1, position: [0.7, 0.45, 7.5], kind: obstacle, radius_m: 0.8}
//
// Every other top-level key of the file (textures, planes, movers, ...) is the simulator's and is
// not looked at. In an entry, kind (known or obstacle) and radius_m are checked but not kept: what
// is an obstacle is the scenario's `obstacles:` list, not the file's.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vergence/active/active_mapper.hpp"

namespace vergence::active {

// The landmarks of `yaml_text` in file order, read with the common YAML reader. Throws ActiveError
// "SOURCE:LINE: expected WHAT, got VALUE (KEY)" naming the entry and the key that is wrong (a
// missing label or position, a position that is not 3 finite numbers, a duplicate label, an
// unknown key, a kind other than known or obstacle, a negative radius_m).
std::vector<Landmark> parse_landmarks(const std::string& yaml_text, const std::string& source);
// The same, read from a file (a regular file of at most common::kMaxYamlFileBytes); ActiveError
// naming the file when it cannot be read.
std::vector<Landmark> load_landmarks(const std::filesystem::path& file);

}  // namespace vergence::active
