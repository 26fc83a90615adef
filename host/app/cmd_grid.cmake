# `vergence grid slam LOG`: the local SLAM of §II-A on a laser log, CARMEN or MCAP (docs/grid.md).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_grid.cpp)
target_link_libraries(vergence PRIVATE vergence::grid vergence::coop vergence::record
                                       nlohmann_json::nlohmann_json)
