# `vergence demo`: a scripted headlink session (scripts/demo runs it against vergence-hil).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_demo.cpp)
target_link_libraries(vergence PRIVATE vergence::link)
