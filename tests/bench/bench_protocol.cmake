# headlink: encode/decode per message, CAN fragmentation + reassembly, stream framing.
vergence_add_benchmark(bench_protocol SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_protocol.cpp
  LIBS vergence::headlink)
