# Neither hil nor host: the transitive case goes through it.
add_library(fixture_fw_core STATIC ../empty.c)
if(FIXTURE_CASE STREQUAL "transitive")
  target_link_libraries(fixture_fw_core PUBLIC fixture_host_link)
endif()
