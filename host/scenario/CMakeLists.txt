# vergence::scenario — the scenario files of `vergence run` (config/scenarios/): reading one
# with the common YAML reader, resolving a name under the configuration folder, and checking
# every file and landmark label it names before a run starts. Used by the app and by host/sim
# (the campus scenario shares its error and its file reading), so that neither links the other.
add_library(vergence_scenario STATIC src/scenario.cpp)
add_library(vergence::scenario ALIAS vergence_scenario)
target_include_directories(vergence_scenario PUBLIC include)
target_link_libraries(vergence_scenario
  PUBLIC vergence::common vergence::active vergence::nav
  PRIVATE yaml-cpp)
vergence_warnings(vergence_scenario)
