# The whole corridor-round-trip run through the library entry points of `vergence run` (issue
# 17): its real-time factor, by the wall clock and by the process's CPU time; recorded, replayed,
# and served live to ten clients (issue 20's load test).
if(TARGET vergence_sim)
  vergence_add_benchmark(bench_run SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_run.cpp
    LIBS vergence::app_run vergence::sim vergence::record vergence::headlink_frames
         vergence::live)
endif()
