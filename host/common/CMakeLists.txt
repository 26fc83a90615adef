# vergence::common — the few things every host library shares: the ground pose and the head's
# joint angles (pose.hpp), the angle wrap (angles.hpp), reading a config or map file with the
# checks every reader needs (a regular file, a bounded size), and the central-difference
# Jacobian every analytic Jacobian is tested against (numeric_jacobian.hpp), and the YAML reader
# every config parser uses (yaml_reader.hpp: file, line and key path in every error, ranges
# checked where a value is read; its users link yaml-cpp). Header-only; the standard library and
# Eigen.
add_library(vergence_common INTERFACE)
add_library(vergence::common ALIAS vergence_common)
target_include_directories(vergence_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_common INTERFACE Eigen3::Eigen)
target_compile_features(vergence_common INTERFACE cxx_std_20)
