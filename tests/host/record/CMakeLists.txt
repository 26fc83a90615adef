# Tests of vergence::record: round trips of every compression, filtering by time and topic,
# CRCs, truncation at every offset of a small file and at random offsets of a larger one,
# files built by hand (unknown opcodes, no summary), the TopicWriter's ROS 2 conventions; and
# the files read by readers we did not write (@mcap/core, @foxglove/rosmsg2-serialization).
vergence_add_gtest(record_test
  SOURCES writer_reader_test.cpp truncation_test.cpp hand_built_test.cpp topic_writer_test.cpp
  LIBS vergence::record vergence::topics PREFIX record.)
# A replay's window (--from/--to), the gate of its sinks and --realtime's pacing, on a fake clock.
vergence_add_gtest(record_replay_options_test SOURCES replay_options_test.cpp
  LIBS vergence::record vergence::topics PREFIX record.)
# Readers we did not write, from the lock file in tests/js (scripts/setup installs them).
vergence_add_gtest(record_external_test SOURCES external_readers_test.cpp
  LIBS vergence::record vergence::topics nlohmann_json::nlohmann_json TIMEOUT 300 PREFIX record.)
