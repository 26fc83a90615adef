# Tests link what they test, from every layer: never a break.
add_library(fixture_hil_test STATIC ../empty.c)
target_link_libraries(fixture_hil_test PRIVATE fixture_bridges fixture_host_link)
