# The simulated robot: the one host folder that may link hil.
add_library(fixture_sim STATIC ../../empty.c)
target_link_libraries(fixture_sim PUBLIC fixture_bridges)
