# Tests of vergence::live against clients we did not write (tests/js: @foxglove/ws-protocol,
# ws; scripts/setup installs them from the lock file). Loopback only.
vergence_add_gtest(live_protocol_test SOURCES protocol_test.cpp LIBS vergence::live PREFIX live.)
vergence_add_gtest(live_server_test SOURCES server_test.cpp
  LIBS vergence::live nlohmann_json::nlohmann_json TIMEOUT 120 PREFIX live.)
vergence_add_gtest(live_www_test SOURCES www_test.cpp LIBS vergence::live PREFIX live.)
# The dashboard page in headless chromium (puppeteer-core, tests/js) against a server this test
# feeds: the head controller's status, its link lost, channels of changed types, the grid
# vehicles' maps.
vergence_add_gtest(live_dashboard_test SOURCES dashboard_page_test.cpp
  LIBS vergence::live nlohmann_json::nlohmann_json LABELS system TIMEOUT 180 PREFIX live.)
# The dashboard's CDR decoder on schemas a run does not send (constants, bounds, fixed arrays of
# messages, every primitive), against @foxglove/rosmsg2-serialization's writer and reader.
if(NOT VERGENCE_FUZZ)
  add_test(NAME live.ros2cdr_synthetic COMMAND node ${PROJECT_SOURCE_DIR}/tests/js/ros2cdr_check.mjs)
  set_tests_properties(live.ros2cdr_synthetic PROPERTIES LABELS unit TIMEOUT 60)
endif()
# The server with no file descriptor left (EMFILE): accepts pause, the waiting client is served.
vergence_add_gtest(live_accept_test SOURCES accept_test.cpp LIBS vergence::live TIMEOUT 60
  PREFIX live.)
