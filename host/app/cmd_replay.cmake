# `vergence replay`: a recorded run again from its recording, no robot, no emulator (issue 18).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_replay.cpp
                                ${CMAKE_CURRENT_LIST_DIR}/src/replay_vehicles.cpp)
target_link_libraries(vergence PRIVATE vergence::app_run vergence::record vergence::live)
