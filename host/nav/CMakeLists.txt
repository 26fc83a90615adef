# vergence::nav — navigation of the active-vision robot (Davison & Murray 2002, §VI and §VIII):
# plans of waypoints in the world frame (YAML, config/plans/), the pure-pursuit steering law, the
# speed law, movement in steps or continuously, and obstacle rules attached to labelled
# landmarks. Pure logic on the current estimates: no OpenCV, no transport, no clock.
add_library(vergence_nav
  src/plan.cpp
  src/navigator.cpp)
add_library(vergence::nav ALIAS vergence_nav)
target_include_directories(vergence_nav PUBLIC include)
target_link_libraries(vergence_nav PUBLIC vergence::slam vergence::common PRIVATE yaml-cpp)
vergence_warnings(vergence_nav)
