# vergence_world: the simulated world the robot's sensors see — scene description (YAML), stereo
# renderer, 2D laser scanner and GPS receiver. Depends on no host/ library: host-side source
# interfaces are implemented by adapters that the emulator or the app wire.
add_library(vergence_world
  src/scene.cpp
  src/texture.cpp
  src/rig.cpp
  src/renderer.cpp
  src/laser.cpp
  src/gps.cpp)
add_library(vergence::world ALIAS vergence_world)
target_include_directories(vergence_world PUBLIC include)
target_link_libraries(vergence_world PUBLIC Eigen3::Eigen ${OpenCV_LIBS} PRIVATE vergence::plant yaml-cpp)
target_include_directories(vergence_world SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
vergence_warnings(vergence_world)
