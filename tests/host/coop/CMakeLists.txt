# Tests of vergence_coop. DDS stays on loopback (cyclonedds-loopback.xml, set by the tests).
vergence_add_gtest(coop_messages_test SOURCES messages_test.cpp LIBS vergence::coop)
vergence_add_gtest(coop_coop_node_test SOURCES coop_node_test.cpp LIBS vergence::coop TIMEOUT 60)
vergence_add_gtest(coop_vehicle_topics_test SOURCES vehicle_topics_test.cpp LIBS vergence::coop Eigen3::Eigen)
vergence_add_gtest(coop_vehicle_outputs_test SOURCES vehicle_outputs_test.cpp LIBS vergence::coop
                   nlohmann_json::nlohmann_json)
vergence_add_gtest(coop_vehicle_log_test SOURCES vehicle_log_test.cpp LIBS vergence::coop Eigen3::Eigen)
vergence_add_gtest(coop_log_topics_test SOURCES log_topics_test.cpp LIBS vergence::coop)
