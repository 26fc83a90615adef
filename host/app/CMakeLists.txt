# The `vergence` executable. Each subcommand is host/app/src/cmd_<name>.cpp plus a fragment
# host/app/cmd_<name>.cmake that adds the source and the libraries it needs:
#   target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_<name>.cpp)
#   target_link_libraries(vergence PRIVATE vergence::<lib> ...)
add_executable(vergence src/main.cpp)
target_include_directories(vergence PRIVATE include)
target_link_libraries(vergence PRIVATE CLI11::CLI11)
vergence_warnings(vergence)
file(GLOB _vergence_cmd_fragments CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cmake")
list(SORT _vergence_cmd_fragments)
foreach(f IN LISTS _vergence_cmd_fragments)
  include(${f})
endforeach()
