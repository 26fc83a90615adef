# Vision and world (issue #8): rendering, measurement and acquisition on the default corridor.
vergence_add_benchmark(bench_vision SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_vision.cpp
  LIBS vergence::vision vergence::world)
