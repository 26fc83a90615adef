# SLAM filter costs against the map size (issue 7): prediction O(N), one (alpha, e, gamma)
# update O(N^2), the naive dense update as the baseline, and one lookahead candidate.
if(TARGET vergence_slam)
  vergence_add_benchmark(bench_slam SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_slam.cpp
                         LIBS vergence::slam)
endif()
