# The `vergence` executable. Each subcommand is host/app/src/cmd_<name>.cpp plus a fragment
# host/app/cmd_<name>.cmake that adds the source and the libraries it needs:
#   target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_<name>.cpp)
#   target_link_libraries(vergence PRIVATE vergence::<lib> ...)
# The pipeline of `vergence run` (scenario, the robot port over a link, active SLAM loop,
# outputs) as a library, so that tests and benchmarks drive it without the CLI. No hil: the
# simulated robot is host/sim (vergence::sim), which the executable links when VERGENCE_WITH_SIM.
# The stderr console (a status line redrawn in place, messages on lines of their own), shared by
# the pipeline and the commands.
add_library(vergence_app_console STATIC src/console.cpp)
add_library(vergence::app_console ALIAS vergence_app_console)
target_include_directories(vergence_app_console PUBLIC include)
vergence_warnings(vergence_app_console)

file(GLOB _vergence_run_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/run/*.cpp")
add_library(vergence_app_run STATIC ${_vergence_run_sources})
add_library(vergence::app_run ALIAS vergence_app_run)
target_include_directories(vergence_app_run PUBLIC include)
target_link_libraries(vergence_app_run
  PUBLIC vergence::common vergence::active vergence::slam vergence::nav vergence::vision vergence::link
         vergence::topics vergence::report vergence::app_console Eigen3::Eigen
  # fw_core: the firmware's own trajectory planner prices the saccades (robot_front_end.cpp).
  PRIVATE vergence::fw_core nlohmann_json::nlohmann_json yaml-cpp fmt::fmt)
vergence_warnings(vergence_app_run)

# The robot's safety wiring (the e-stop input to the head controller's quick stop): GPIO and the
# link only, so that the VM tests (tests/vm) run it against gpio-sim without the rest of the app.
if(TARGET vergence_gpio)
  add_library(vergence_app_safety STATIC src/safety/estop_guard.cpp)
  add_library(vergence::app_safety ALIAS vergence_app_safety)
  target_include_directories(vergence_app_safety PUBLIC include)
  target_link_libraries(vergence_app_safety PUBLIC vergence::gpio vergence::link)
  vergence_warnings(vergence_app_safety)
endif()

add_executable(vergence src/main.cpp)
target_include_directories(vergence PRIVATE include)
target_link_libraries(vergence PRIVATE CLI11::CLI11 vergence::app_console)
vergence_warnings(vergence)
file(GLOB _vergence_cmd_fragments CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cmake")
list(SORT _vergence_cmd_fragments)
foreach(f IN LISTS _vergence_cmd_fragments)
  include(${f})
endforeach()
