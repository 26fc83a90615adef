# Google Benchmark executables, one per area (bench_<area>.cpp). Each file is added when present.
file(GLOB _bench_cmake "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(f IN LISTS _bench_cmake)
  include(${f})
endforeach()
