vergence_add_gtest(link_test
  SOURCES transport_test.cpp inprocess_test.cpp serial_test.cpp socketcan_test.cpp usb_test.cpp
          clock_sync_test.cpp client_test.cpp decode_test.cpp
  LIBS vergence::link)

# A stand-in head controller (FakeNode behind a real transport) for the CLI tests here and the
# VM tests (tests/vm).
add_executable(fake_head fake_head.cpp)
target_link_libraries(fake_head PRIVATE vergence::link)
vergence_warnings(fake_head)

if(TARGET vergence)
  vergence_add_gtest(head_cli_test SOURCES cli_test.cpp LIBS vergence::headlink)
  target_compile_definitions(head_cli_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>"
                                                   FAKE_HEAD_EXE="$<TARGET_FILE:fake_head>")
  add_dependencies(head_cli_test vergence fake_head)
endif()
