# vergence::robot — the robot as the host's pipelines see it: the RobotPort interface and the
# exceptions that end a run (robot_port.hpp), the real robot over headlink (ClientRobot: a
# link::Client and a vision::CameraSource), RobotFrontEnd (active::FrontEnd over any RobotPort,
# publishing each frame onto the typed stream) and the head's parameters by name. No hil: the
# simulated robot (host/sim's SimRobot) implements RobotPort from above.
add_library(vergence_robot STATIC
  src/client_robot.cpp
  src/head_params.cpp
  src/port_log.cpp
  src/robot_front_end.cpp)
add_library(vergence::robot ALIAS vergence_robot)
target_include_directories(vergence_robot PUBLIC include)
target_link_libraries(vergence_robot
  PUBLIC vergence::common vergence::active vergence::slam vergence::vision vergence::link
         vergence::topics vergence::headlink_frames Eigen3::Eigen
  # fw_core: the firmware's own trajectory planner prices the saccades (robot_front_end.cpp).
  PRIVATE vergence::fw_core)
vergence_warnings(vergence_robot)

# The link's headlink frames on the typed stream (headlink_frames.hpp): the link and the topics
# only, so that `vergence head` (and its lean VM build, tests/vm) records and decodes them
# without the vision.
add_library(vergence_headlink_frames STATIC src/headlink_frames.cpp src/head_status.cpp)
add_library(vergence::headlink_frames ALIAS vergence_headlink_frames)
target_include_directories(vergence_headlink_frames PUBLIC include)
target_link_libraries(vergence_headlink_frames PUBLIC vergence::link vergence::topics)
vergence_warnings(vergence_headlink_frames)

# The robot's safety wiring (the e-stop input to the head controller's quick stop): GPIO and the
# link only, so that the VM tests (tests/vm) run it against gpio-sim without the rest.
if(TARGET vergence_gpio)
  add_library(vergence_robot_safety STATIC src/estop_guard.cpp)
  add_library(vergence::robot_safety ALIAS vergence_robot_safety)
  target_include_directories(vergence_robot_safety PUBLIC include)
  target_link_libraries(vergence_robot_safety PUBLIC vergence::gpio vergence::link)
  vergence_warnings(vergence_robot_safety)
endif()
