# `vergence record info` and `record export`: what a recording holds, one topic out (host/record, issue 18).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_record.cpp)
target_link_libraries(vergence PRIVATE vergence::record vergence::coop vergence::robot nlohmann_json::nlohmann_json)
