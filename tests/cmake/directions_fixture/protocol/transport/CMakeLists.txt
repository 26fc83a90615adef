add_library(fixture_transport STATIC ../../empty.c)
target_link_libraries(fixture_transport PUBLIC fixture_headlink)
if(FIXTURE_CASE STREQUAL "link_only")
  # A static library records a PRIVATE link as $<LINK_ONLY:...> in INTERFACE_LINK_LIBRARIES.
  target_link_libraries(fixture_transport PRIVATE fixture_host_link)
elseif(FIXTURE_CASE STREQUAL "protocol_hil")
  target_link_libraries(fixture_transport PRIVATE fixture_emulator)
endif()
