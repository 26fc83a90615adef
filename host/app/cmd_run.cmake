# `vergence run`: the active-vision robot end to end on a scenario (issue #9).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_run.cpp
                                ${CMAKE_CURRENT_LIST_DIR}/src/live_option.cpp)
target_link_libraries(vergence PRIVATE vergence::app_run vergence::record vergence::live
                      vergence::robot_safety nlohmann_json::nlohmann_json)
# The simulation path (`run --scenario` without a link, and the cooperative-grid scenarios).
if(VERGENCE_WITH_SIM)
  target_link_libraries(vergence PRIVATE vergence::sim)
  target_compile_definitions(vergence PRIVATE VERGENCE_WITH_SIM=1)
else()
  target_compile_definitions(vergence PRIVATE VERGENCE_WITH_SIM=0)
endif()
target_compile_definitions(vergence PRIVATE VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
