add_library(fixture_host_link STATIC ../empty.c)
add_library(fixture::host_link ALIAS fixture_host_link)
if(FIXTURE_CASE STREQUAL "host_hil")
  target_link_libraries(fixture_host_link PRIVATE fixture_emulator)
elseif(FIXTURE_CASE STREQUAL "through_sim")
  # host/sim may link hil, but a host library that links host/sim reaches hil through it.
  target_link_libraries(fixture_host_link PUBLIC fixture_sim)
endif()
add_subdirectory(sim)
# Stands for the `vergence` executable: named in EXCEPT, it may link host/sim.
add_library(fixture_app STATIC ../empty.c)
target_link_libraries(fixture_app PRIVATE fixture_sim fixture_host_link)
