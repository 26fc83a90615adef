add_library(fixture_host_link STATIC ../empty.c)
add_library(fixture::host_link ALIAS fixture_host_link)
