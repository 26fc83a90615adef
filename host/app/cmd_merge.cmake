# `vergence merge`: offline merge of two map_server maps (host/grid, issue #10).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_merge.cpp)
target_link_libraries(vergence PRIVATE vergence::grid nlohmann_json::nlohmann_json)
