# vergence::active — the active-vision SLAM policy of Davison & Murray 2002 as a library: the
# filter and its models, feature selection by V_S (§V-A), fixation switching with the lookahead
# (§V-B), map upkeep (§V-C), scripted fixation (§IV), known and prior landmarks (§VII). It sees
# the robot only through active::FrontEnd (the head, the cameras' measurements, odometry and
# time), so it is tested without a robot or an emulator. Eigen and host/slam only: no OpenCV, no
# transport, no clock of the wall. It reads its prior-knowledge file itself (landmark_file.hpp: the
# `landmarks:` of a world file, yaml-cpp inside), so the robot path needs no hil/world for it.
add_library(vergence_active src/active_mapper.cpp src/landmark_file.cpp)
add_library(vergence::active ALIAS vergence_active)
target_include_directories(vergence_active PUBLIC include)
target_link_libraries(vergence_active PUBLIC vergence::slam vergence::common Eigen3::Eigen
                      PRIVATE yaml-cpp)
vergence_warnings(vergence_active)
