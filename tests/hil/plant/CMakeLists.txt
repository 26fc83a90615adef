# Unit tests of the plant models: step responses against their analytic solutions, sensors,
# the vehicle's kinematics and slip statistics, and the config loader's errors.
vergence_add_gtest(hil_plant_test
  SOURCES
    axis_test.cpp
    config_test.cpp
    encoder_test.cpp
    limit_switch_test.cpp
    linear_test.cpp
    plant_test.cpp
    random_test.cpp
    vehicle_test.cpp
  LIBS vergence::plant
  LABELS unit)
