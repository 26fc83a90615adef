# Real-time factor of the emulator (firmware core + plant, six axes, 10 kHz, plant substeps).
vergence_add_benchmark(bench_hil SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_hil.cpp LIBS vergence::emulator)
