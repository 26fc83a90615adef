# Servo tick cost of the firmware core (BM_ServoTick6Axes) and the saccade-duration function.
vergence_add_benchmark(bench_firmware_core
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_firmware_core.cpp
  LIBS vergence::fw_core)
