# `vergence head ...`: inspect, drive and configure the head controller over CAN, USB or serial.
# src/link_options.cpp: the --can/--usb/--serial options and session, shared with `vergence run`.
# record, headlink_frames, topics: `head monitor --record` and `head decode FILE.mcap`; live:
# `head monitor --live`.
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_head.cpp
                               ${CMAKE_CURRENT_LIST_DIR}/src/link_options.cpp)
target_link_libraries(vergence PRIVATE vergence::link vergence::gpio vergence::common
                                       vergence::record vergence::headlink_frames vergence::topics
                                       vergence::live
                                       nlohmann_json::nlohmann_json)
