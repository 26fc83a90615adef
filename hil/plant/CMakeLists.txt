# vergence_plant: the physical models that stand in for the hardware (motors, gearboxes,
# encoders, limit switches, the vehicle). Standard library only, plus yaml-cpp for the config.
add_library(vergence_plant
  src/axis.cpp
  src/config.cpp
  src/encoder.cpp
  src/limit_switch.cpp
  src/linear.cpp
  src/plant.cpp
  src/random.cpp
  src/vehicle.cpp)
add_library(vergence::plant ALIAS vergence_plant)
target_include_directories(vergence_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_plant PRIVATE yaml-cpp)
target_compile_features(vergence_plant PUBLIC cxx_std_20)
vergence_warnings(vergence_plant)
