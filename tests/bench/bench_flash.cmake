# Firmware update throughput against the emulated head controller (0 % and 5 % frame loss,
# stop-and-wait and pipelined writes).
vergence_add_benchmark(bench_flash SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_flash.cpp
  LIBS vergence::link vergence_emulator_bridges)
if(TARGET bench_flash)  # benchmarks are not built in the sanitizer and fuzz builds
  target_include_directories(bench_flash PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
