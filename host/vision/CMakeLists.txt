# vergence_vision: camera and stereo models, stereo calibration, head kinematics, Shi-Tomasi
# acquisition, NSSD search in the ellipses S projects, and the idealised (alpha, e, gamma)
# measurement (Davison & Murray 2002, section III). Never includes hil/ or the link.
add_library(vergence_vision
  src/camera.cpp
  src/calibration.cpp
  src/head.cpp
  src/patch.cpp
  src/measurement.cpp
  src/video_source.cpp)
add_library(vergence::vision ALIAS vergence_vision)
target_include_directories(vergence_vision PUBLIC include)
target_link_libraries(vergence_vision PUBLIC vergence::common Eigen3::Eigen ${OpenCV_LIBS} PRIVATE yaml-cpp)
target_include_directories(vergence_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
vergence_warnings(vergence_vision)
