# Tests of vergence::common: the shared value types and helpers of the host libraries.
vergence_add_gtest(common_test SOURCES angles_test.cpp yaml_reader_test.cpp base64_test.cpp LIBS vergence::common yaml-cpp)
