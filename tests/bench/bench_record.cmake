# The MCAP recorder (host/record, issue 18): writer throughput for stereo 640×480 frames with
# each compression, in bytes of input per second.
vergence_add_benchmark(bench_record SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_record.cpp
  LIBS vergence::record vergence::topics opencv_core opencv_imgcodecs opencv_imgproc)
