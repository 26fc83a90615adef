# vergence::sim — the simulated robot and the simulated vehicles: the only host library that may
# link hil/ (cmake/VergenceDirections.cmake checks it). SimRobot is vergence-hil's emulator (the
# firmware core on the plant) in lockstep with the host over the real stream framing, the world
# renderer as its cameras; the campus scenario feeds coop::run_vehicle with hil/world's laser and
# GPS (sim_sensors.hpp), simulated odometry and the ground truth it is scored against. Left out
# with -DVERGENCE_WITH_SIM=OFF: `vergence` then runs on a robot only, without hil.
add_library(vergence_sim STATIC
  src/sim_robot.cpp
  src/sim_sensors.cpp
  src/campus_scenario.cpp
  src/campus_vehicle.cpp
  src/campus_outputs.cpp
  src/world_files.cpp)
add_library(vergence::sim ALIAS vergence_sim)
target_include_directories(vergence_sim PUBLIC include)
target_link_libraries(vergence_sim
  PUBLIC vergence::robot vergence::scenario vergence::active vergence::coop vergence::grid
         vergence::vision vergence::world Eigen3::Eigen
  PRIVATE vergence::common vergence_emulator_bridges vergence::fw_core nlohmann_json::nlohmann_json yaml-cpp
          fmt::fmt)
vergence_warnings(vergence_sim)
