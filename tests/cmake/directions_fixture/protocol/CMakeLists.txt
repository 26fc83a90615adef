add_library(fixture_headlink INTERFACE)
add_subdirectory(transport)
