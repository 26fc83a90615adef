vergence_add_gtest(vision_camera_test SOURCES camera_test.cpp LIBS vergence::vision)
vergence_add_gtest(vision_head_test SOURCES head_test.cpp LIBS vergence::vision)
vergence_add_gtest(vision_patch_test SOURCES patch_test.cpp LIBS vergence::vision)
vergence_add_gtest(vision_calibration_test SOURCES calibration_test.cpp LIBS vergence::vision
  TIMEOUT 300)
# OpenCV's GStreamer backend, probed when a source does not open, leaks from a plugin it
# unloads (no symbol to suppress); leak checking is off for this binary only, ASan stays on.
vergence_add_gtest(vision_video_source_test SOURCES video_source_test.cpp LIBS vergence::vision
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
# Rendered scenes: the front end against hil/world through the simulated camera source
# (sim_camera_source.hpp is the adapter the emulator/app would wire; tests may link both).
vergence_add_gtest(vision_measurement_test SOURCES measurement_test.cpp
  LIBS vergence::vision vergence::world TIMEOUT 300)
