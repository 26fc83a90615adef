# A tiny project laid out like Vergence, for tests/cmake: FIXTURE_CASE picks how (or whether)
# something under hil/ or protocol/ reaches a target under host/, or something under host/ (other
# than host/sim and the app) or protocol/ reaches one under hil/.
cmake_minimum_required(VERSION 3.25)
project(directions_fixture LANGUAGES C)
set(FIXTURE_CASE clean CACHE STRING
  "clean, direct, interface, link_only, transitive, alias, host_hil, through_sim or protocol_hil")
include("${VERGENCE_CMAKE_DIR}/VergenceDirections.cmake")
add_subdirectory(host)
add_subdirectory(firmware)
add_subdirectory(protocol)
add_subdirectory(hil)
add_subdirectory(tests)
vergence_forbid_links(FROM hil protocol TO host)
vergence_forbid_links(FROM host TO hil EXCEPT host/sim fixture_app)
vergence_forbid_links(FROM protocol TO hil)
