# The whole host pipeline (issue #9): one camera frame's work at 20, 50 and 100 features.
vergence_add_benchmark(bench_system SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_system.cpp
  LIBS vergence::slam vergence::vision vergence::world)
