# `vergence head ...`: inspect, drive and configure the head controller over CAN, USB or serial.
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_head.cpp)
target_link_libraries(vergence PRIVATE vergence::link nlohmann_json::nlohmann_json)
