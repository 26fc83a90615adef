# `vergence record info`: what a recording holds (host/record, issue 18).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_record.cpp)
target_link_libraries(vergence PRIVATE vergence::record nlohmann_json::nlohmann_json)
