# headlink: the protocol between head controller and host. Freestanding, compiled by both.
add_library(headlink INTERFACE)
add_library(vergence::headlink ALIAS headlink)
target_include_directories(headlink INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(headlink INTERFACE cxx_std_20)

# Instantiates every codec, the CAN and stream framing with the project's warnings, in every
# build: in the firmware preset this proves the library compiles freestanding for the
# Cortex-M4 (-fno-exceptions -fno-rtti, no heap).
add_library(headlink_selfcheck STATIC src/selfcheck.cpp)
target_link_libraries(headlink_selfcheck PRIVATE headlink)
vergence_warnings(headlink_selfcheck)

# The Linux transports (protocol/transport) and the host tools are never built for the firmware.
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(transport)
  add_subdirectory(tools)
endif()
