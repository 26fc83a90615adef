vergence_add_benchmark(bench_link SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_link.cpp LIBS vergence::link)
if(TARGET bench_link)  # benchmarks are not built in the sanitizer and fuzz builds
  target_include_directories(bench_link PRIVATE ${PROJECT_SOURCE_DIR}/tests/host/link)
endif()
