# headlink tests: catalogue round trips, golden vectors, compatibility, framing, bus load.
vergence_add_gtest(headlink_messages_test SOURCES messages_test.cpp LIBS vergence::headlink)
