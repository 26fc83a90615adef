# Tests of vergence::robot: the real robot's port (ClientRobot) against the emulated head
# controller (firmware core and plant) over an in-process headlink session. The whole robot path
# against `vergence-hil --pty` and the `vergence run` CLI is tests/host/app/robot_path_test.cpp.
vergence_add_gtest(robot_test
  SOURCES client_robot_estop_test.cpp headlink_frames_test.cpp head_status_test.cpp
          robot_front_end_test.cpp
  LIBS vergence::robot vergence::emulator vergence_emulator_bridges
  TIMEOUT 120)
