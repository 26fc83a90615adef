# Tests of vergence::report: the metrics on hand-built records, every output file read back, and
# the RunCollector reading a stream of messages into the record. The slam tests' support gives
# report_test.cpp its exact χ² reference.
vergence_add_gtest(report_test
  SOURCES report_test.cpp collector_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../slam/test_support.cpp
  LIBS vergence::report vergence::slam nlohmann_json::nlohmann_json yaml-cpp)
target_include_directories(report_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../slam)
