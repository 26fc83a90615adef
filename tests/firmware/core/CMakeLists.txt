# Host unit tests of the firmware core, one file per module.
vergence_add_gtest(fw_core_test
  SOURCES
    axis_test.cpp
    controller_test.cpp
    dispatcher_test.cpp
    fixed_test.cpp
    odometry_test.cpp
    params_test.cpp
    trajectory_runner_test.cpp
    trajectory_test.cpp
  LIBS vergence::fw_core)
