# headlink tests: catalogue round trips, golden vectors, compatibility, framing, bus load.
vergence_add_gtest(headlink_messages_test SOURCES messages_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_can_test SOURCES can_test.cpp LIBS vergence::headlink)
vergence_add_gtest(headlink_stream_test SOURCES stream_test.cpp LIBS vergence::headlink)
