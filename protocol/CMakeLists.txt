# headlink: the protocol between head controller and host. Freestanding, compiled by both.
add_library(headlink INTERFACE)
add_library(vergence::headlink ALIAS headlink)
target_include_directories(headlink INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(headlink INTERFACE cxx_std_20)
