#include "vergence/sim/world_files.hpp"

namespace vergence::sim {

void check_world_file(const std::filesystem::path& file) {
  static_cast<void>(world::load_scene(file.string()));
}

std::vector<active::Landmark> scene_landmarks(const world::Scene& scene) {
  std::vector<active::Landmark> out;
  out.reserve(scene.landmarks.size());
  for (const auto& l : scene.landmarks)
    out.push_back({l.label, l.position});
  return out;
}

}  // namespace vergence::sim
