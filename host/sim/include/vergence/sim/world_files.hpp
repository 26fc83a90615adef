// The simulated world's file as the host's run sees it: the whole world checked before a
// simulated run starts (a scenario check reads only its landmarks, active::load_landmarks), and
// the loaded scene's landmarks as the active mapper's prior knowledge.
#pragma once

#include <filesystem>
#include <vector>

#include "vergence/active/active_mapper.hpp"
#include "vergence/world/scene.hpp"

namespace vergence::sim {

// Loads the world file whole (textures, surfaces, landmarks, movers) and drops it: throws
// world::WorldError naming the file and the key when any of it is wrong.
void check_world_file(const std::filesystem::path& file);

// The scene's landmarks (label and position in W) in the scene's order.
std::vector<active::Landmark> scene_landmarks(const world::Scene& scene);

}  // namespace vergence::sim
