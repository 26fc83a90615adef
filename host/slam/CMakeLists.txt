# vergence::slam — the EKF of the active-vision robot (Davison & Murray 2002, §II and §V):
# state, motion models, the idealised-head measurement model, the filter, feature scoring and
# the covariance lookahead. Pure estimation: Eigen only, no OpenCV, no transport, no clock.
add_library(vergence_slam
  src/motion_model.cpp
  src/head_model.cpp
  src/filter.cpp
  src/selection.cpp
  src/lookahead.cpp)
add_library(vergence::slam ALIAS vergence_slam)
target_include_directories(vergence_slam PUBLIC include)
target_link_libraries(vergence_slam PUBLIC vergence::common Eigen3::Eigen)
vergence_warnings(vergence_slam)
