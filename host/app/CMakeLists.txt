# The `vergence` executable. Each subcommand is host/app/src/cmd_<name>.cpp plus a fragment
# host/app/cmd_<name>.cmake that adds the source and the libraries it needs:
#   target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_<name>.cpp)
#   target_link_libraries(vergence PRIVATE vergence::<lib> ...)
# The pipeline of `vergence run` (the wiring of one run: the robot port, the active mapper, the
# navigator and the stream) as a library, so that tests and benchmarks drive it without the CLI.
# The robot port, the real robot and the front end are host/robot (vergence::robot), the
# scenario files host/scenario (vergence::scenario). No hil: the simulated robot is host/sim
# (vergence::sim), which the executable links when VERGENCE_WITH_SIM.
# The stderr console (a status line redrawn in place, messages on lines of their own), shared by
# the pipeline and the commands.
add_library(vergence_app_console STATIC src/console.cpp)
add_library(vergence::app_console ALIAS vergence_app_console)
target_include_directories(vergence_app_console PUBLIC include)
vergence_warnings(vergence_app_console)

add_library(vergence_app_run STATIC src/run/pipeline.cpp)
add_library(vergence::app_run ALIAS vergence_app_run)
target_include_directories(vergence_app_run PUBLIC include)
target_link_libraries(vergence_app_run
  PUBLIC vergence::robot vergence::scenario vergence::active vergence::nav vergence::vision
         vergence::topics vergence::report vergence::app_console Eigen3::Eigen)
vergence_warnings(vergence_app_run)

add_executable(vergence src/main.cpp)
target_include_directories(vergence PRIVATE include)
target_link_libraries(vergence PRIVATE CLI11::CLI11 vergence::app_console)
vergence_warnings(vergence)
# <prefix>/bin/vergence, beside <prefix>/share/vergence/www (the live view's dashboard page,
# host/live), where live::default_www_root() looks for it.
install(TARGETS vergence RUNTIME DESTINATION bin)
file(GLOB _vergence_cmd_fragments CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cmake")
list(SORT _vergence_cmd_fragments)
foreach(f IN LISTS _vergence_cmd_fragments)
  include(${f})
endforeach()
