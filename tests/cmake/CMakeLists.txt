# The layout's directions are checked at configure time (cmake/VergenceDirections.cmake). These
# tests configure a tiny project laid out like this one (directions_fixture/) in each case: the
# clean layout configures (host/sim and the app linking hil included); every way of reaching
# host/ from hil/ or protocol/, or hil/ from the rest of host/ or from protocol/, fails, naming
# the target and the forbidden dependency. Without the check the failing cases would configure, and
# their tests fail.
function(_vergence_directions_case name expect)
  add_test(NAME cmake.directions.${name}
    COMMAND ${CMAKE_COMMAND} -DCASE=${name} "-DEXPECT=${expect}"
            -DFIXTURE=${CMAKE_CURRENT_SOURCE_DIR}/directions_fixture
            -DBINARY=${CMAKE_CURRENT_BINARY_DIR}/directions_${name}
            -DVERGENCE_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake "-DGENERATOR=${CMAKE_GENERATOR}"
            -DC_COMPILER=${CMAKE_C_COMPILER}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/directions_case.cmake)
  set_tests_properties(cmake.directions.${name} PROPERTIES LABELS unit TIMEOUT 120)
endfunction()

_vergence_directions_case(clean "")
_vergence_directions_case(direct
  "target 'fixture_emulator' \\(hil\\) links 'fixture_host_link' \\(host\\): fixture_emulator -> fixture_host_link")
_vergence_directions_case(alias
  "target 'fixture_emulator' \\(hil\\) links 'fixture_host_link' \\(host\\)")
_vergence_directions_case(interface
  "target 'fixture_bridges' \\(hil\\) links 'fixture_host_link' \\(host\\): fixture_bridges -> fixture_host_link")
_vergence_directions_case(link_only
  "target 'fixture_transport' \\(protocol/transport\\) links 'fixture_host_link' \\(host\\)")
_vergence_directions_case(host_hil
  "host/ must not depend on hil/ \\(only host/sim, fixture_app may\\).*target 'fixture_host_link' \\(host\\) links 'fixture_emulator' \\(hil\\): fixture_host_link -> fixture_emulator")
_vergence_directions_case(through_sim
  "target 'fixture_host_link' \\(host\\) links 'fixture_bridges' \\(hil\\): fixture_host_link -> fixture_sim -> fixture_bridges")
_vergence_directions_case(protocol_hil
  "protocol/ must not depend on hil/.*target 'fixture_transport' \\(protocol/transport\\) links 'fixture_emulator' \\(hil\\)")
_vergence_directions_case(transitive
  "target 'fixture_emulator' \\(hil\\) links 'fixture_host_link' \\(host\\): fixture_emulator -> fixture_fw_core -> fixture_host_link")

# The robot path without hil (VERGENCE_WITH_SIM=OFF): configured, not built, so that it costs a
# few seconds (docs/architecture.md).
if(CMAKE_GENERATOR STREQUAL "Ninja" AND CMAKE_MAKE_PROGRAM)
  add_test(NAME cmake.robot_path_without_hil
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
            -DBINARY=${CMAKE_CURRENT_BINARY_DIR}/robot_path_without_hil
            -DNINJA=${CMAKE_MAKE_PROGRAM} -DC_COMPILER=${CMAKE_C_COMPILER}
            -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/robot_path_case.cmake)
  set_tests_properties(cmake.robot_path_without_hil PROPERTIES LABELS unit TIMEOUT 120)
endif()
