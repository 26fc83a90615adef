# vergence_grid: occupancy grids, scan-matching SLAM, the GPS EKF, map merging and moving objects
# (Li & Nashashibi, ICARCV 2012). See docs/grid.md.
add_library(vergence_grid
  src/occupancy_grid.cpp
  src/map_io.cpp
  src/scan_matcher.cpp
  src/local_mapper.cpp
  src/gps_ekf.cpp
  src/geodesy.cpp
  src/laser_log.cpp
  src/log_slam.cpp
  src/merge_objective.cpp
  src/genetic_merger.cpp
  src/map_merge.cpp
  src/feature_merger.cpp
  src/moving_objects.cpp
  src/world2d.cpp)
add_library(vergence::grid ALIAS vergence_grid)
target_include_directories(vergence_grid PUBLIC include)
target_link_libraries(vergence_grid PUBLIC vergence::common Eigen3::Eigen ${OpenCV_LIBS} PRIVATE yaml-cpp PkgConfig::GEOGRAPHICLIB)
target_include_directories(vergence_grid SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
vergence_warnings(vergence_grid)
