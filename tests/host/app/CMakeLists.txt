# Tests of the `vergence run` library: scenario files and the pipeline on the
# simulated robot (short runs; the whole scenarios are the system tests in tests/system).
file(GLOB _app_run_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
list(REMOVE_ITEM _app_run_tests "${CMAKE_CURRENT_SOURCE_DIR}/head_motion_test.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/live_cli_test.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/live_grid_cli_test.cpp")
vergence_add_gtest(app_run_test
  SOURCES ${_app_run_tests}
  LIBS vergence::app_run vergence::sim vergence::record vergence::grid vergence::emulator vergence_emulator_bridges
       nlohmann_json::nlohmann_json
       yaml-cpp
  TIMEOUT 300)
target_compile_definitions(app_run_test PRIVATE VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
# robot_path_test.cpp runs the real-robot path against a `vergence-hil --pty` child process and
# the `vergence run` CLI.
if(TARGET vergence-hil)
  target_compile_definitions(app_run_test PRIVATE VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>")
  add_dependencies(app_run_test vergence-hil)
endif()
if(TARGET vergence)
  target_compile_definitions(app_run_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>")
  add_dependencies(app_run_test vergence)
endif()

# `vergence head move/saccade/home/stop` against the firmware core in `vergence-hil --pty`.
if(TARGET vergence-hil AND TARGET vergence)
  vergence_add_gtest(head_motion_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/head_motion_test.cpp
    LABELS hil
    TIMEOUT 120)
  target_compile_definitions(head_motion_test PRIVATE
    VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>" VERGENCE_EXE="$<TARGET_FILE:vergence>")
  add_dependencies(head_motion_test vergence-hil vergence)
endif()

# `vergence run/replay --live` (the active-vision robot and the grid vehicles) served to a
# Foxglove client we did not write (tests/js): realtime runs and vehicle processes, loopback only.
if(TARGET vergence)
  vergence_add_gtest(live_cli_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/live_cli_test.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/live_grid_cli_test.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS system
    TIMEOUT 240)
  target_compile_definitions(live_cli_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>")
  add_dependencies(live_cli_test vergence)
endif()

# The dashboard page of `vergence run --live` in Debian's chromium (headless, puppeteer-core from
# tests/js) and its decoder against @foxglove/rosmsg2-serialization: realtime runs of a minute at
# most, loopback only.
if(TARGET vergence)
  vergence_add_gtest(dashboard_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS system
    TIMEOUT 240)
  target_compile_definitions(dashboard_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>")
  add_dependencies(dashboard_test vergence)
  # head monitor --live against the firmware core in `vergence-hil --pty`.
  if(TARGET vergence-hil)
    target_compile_definitions(dashboard_test PRIVATE
                               VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>")
    add_dependencies(dashboard_test vergence-hil)
  endif()
endif()
