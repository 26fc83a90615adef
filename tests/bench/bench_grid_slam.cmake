# The local SLAM on a laser log (issue 19, `vergence grid slam`): scans per second on a 361-beam
# laser at 5 Hz, and its real-time factor.
vergence_add_benchmark(bench_grid_slam SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_grid_slam.cpp
  LIBS vergence::grid)
