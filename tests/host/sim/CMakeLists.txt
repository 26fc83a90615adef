# Tests of vergence::sim: the simulated robot (the emulator behind the robot port), the laser and
# GPS adapters of hil/world, and the cooperative-grid scenario files.
vergence_add_gtest(sim_test
  SOURCES sim_robot_test.cpp sim_sensors_test.cpp campus_scenario_test.cpp campus_stream_test.cpp
          campus_replay_test.cpp
  LIBS vergence::sim vergence::emulator
  TIMEOUT 300)
target_compile_definitions(sim_test PRIVATE VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
