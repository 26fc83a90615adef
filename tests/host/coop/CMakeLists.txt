# Tests of vergence_coop. DDS stays on loopback (cyclonedds-loopback.xml, set by the tests).
vergence_add_gtest(coop_messages_test SOURCES messages_test.cpp LIBS vergence::coop)
vergence_add_gtest(coop_coop_node_test SOURCES coop_node_test.cpp LIBS vergence::coop TIMEOUT 60)
