# The live view (host/live, issue 20): a camera frame's latency from capture to a Foxglove client
# we did not write (node, tests/js), and the server's CPU at stereo 640×480, 15 Hz.
vergence_add_benchmark(bench_live SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_live.cpp
  LIBS vergence::live vergence::topics nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
       opencv_imgproc Threads::Threads)
