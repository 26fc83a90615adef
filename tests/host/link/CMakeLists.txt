# The client, clock sync and decoding; the transports' own tests are in tests/protocol/transport.
vergence_add_gtest(link_test SOURCES clock_sync_test.cpp client_test.cpp decode_test.cpp
  LIBS vergence::link)

# A stand-in head controller (FakeNode behind a real transport) for the CLI tests here and the
# VM tests (tests/vm).
add_executable(fake_head fake_head.cpp)
target_link_libraries(fake_head PRIVATE vergence::link)
vergence_warnings(fake_head)

if(TARGET vergence)
  vergence_add_gtest(head_cli_test SOURCES cli_test.cpp
    LIBS vergence::headlink vergence::record vergence::topics)
  target_compile_definitions(head_cli_test PRIVATE VERGENCE_EXE="$<TARGET_FILE:vergence>"
                                                   FAKE_HEAD_EXE="$<TARGET_FILE:fake_head>")
  add_dependencies(head_cli_test vergence fake_head)
endif()

# The updater against the emulated head controller (firmware core + the board's bootloader logic).
vergence_add_gtest(link_updater_test SOURCES updater_test.cpp LIBS vergence::link vergence_emulator_bridges)

# `vergence head` against `vergence-hil --pty`: the commands, the monitor, parameters, flashing
# with a synthetic image and the firmware build's own head-controller.bin (scripts/test builds
# the firmware preset first), reconnection after a reset.
if(TARGET vergence AND TARGET vergence-hil)
  set(VERGENCE_FIRMWARE_DIR "${PROJECT_SOURCE_DIR}/build/firmware" CACHE PATH
      "Build directory of the firmware preset (bootloader.elf, head-controller-pil.elf/.bin)")
  vergence_add_gtest(head_hil_test SOURCES head_hil_test.cpp LIBS vergence::link
    LABELS hil TIMEOUT 300)
  target_compile_definitions(head_hil_test PRIVATE
    VERGENCE_EXE="$<TARGET_FILE:vergence>" VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>"
    VERGENCE_FIRMWARE_DIR="${VERGENCE_FIRMWARE_DIR}"
    VERGENCE_VERSION_TEXT="${PROJECT_VERSION}")
  add_dependencies(head_hil_test vergence vergence-hil)

  # `head monitor --record` and `head decode FILE.mcap` against the firmware core; the file
  # read by @mcap/core and rosmsg2-serialization (tests/js, installed by scripts/setup).
  vergence_add_gtest(head_record_hil_test SOURCES head_record_hil_test.cpp
    LIBS vergence::headlink vergence::record vergence::topics nlohmann_json::nlohmann_json
    LABELS hil TIMEOUT 120)
  target_compile_definitions(head_record_hil_test PRIVATE
    VERGENCE_EXE="$<TARGET_FILE:vergence>" VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>")
  add_dependencies(head_record_hil_test vergence vergence-hil)

  # One owner per link: commands one after another, a held link, another user.
  vergence_add_gtest(link_owner_hil_test SOURCES owner_hil_test.cpp LABELS hil TIMEOUT 120)
  target_compile_definitions(link_owner_hil_test PRIVATE
    VERGENCE_EXE="$<TARGET_FILE:vergence>" VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>")
  add_dependencies(link_owner_hil_test vergence vergence-hil)
endif()
