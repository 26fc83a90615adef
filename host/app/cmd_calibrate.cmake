# `vergence calibrate stereo`: chessboard stereo calibration into an OpenCV FileStorage YAML
# (host/vision, issue #8).
target_sources(vergence PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cmd_calibrate.cpp)
target_link_libraries(vergence PRIVATE vergence::vision)
