# vergence::common — the few things every host library shares: the ground pose and the head's
# joint angles (pose.hpp), and reading a config or map file with the checks every reader needs (a
# regular file, a bounded size). Header-only, standard library only.
add_library(vergence_common INTERFACE)
add_library(vergence::common ALIAS vergence_common)
target_include_directories(vergence_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(vergence_common INTERFACE cxx_std_20)
