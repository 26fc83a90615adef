# Closed-loop tests of the emulator: the firmware core against the plant (label hil), and unit
# tests of the emulator's parts (label unit).
vergence_add_gtest(hil_emulator_closed_loop_test
  SOURCES closed_loop_test.cpp
  LIBS vergence::emulator
  LABELS hil)
vergence_add_gtest(hil_emulator_watchdog_test SOURCES watchdog_test.cpp LIBS vergence::emulator LABELS hil)
vergence_add_gtest(hil_emulator_odometry_test SOURCES odometry_test.cpp LIBS vergence::emulator LABELS hil TIMEOUT 300)
vergence_add_gtest(hil_emulator_faults_test SOURCES faults_test.cpp LIBS vergence::emulator LABELS hil)
vergence_add_gtest(hil_emulator_determinism_test SOURCES determinism_test.cpp LIBS vergence::emulator LABELS hil)
vergence_add_gtest(hil_emulator_parts_test SOURCES parts_test.cpp LIBS vergence::emulator LABELS unit)
vergence_add_gtest(hil_emulator_headlink_test SOURCES headlink_test.cpp LIBS vergence::emulator LABELS hil)
vergence_add_gtest(hil_emulator_stream_bridge_test SOURCES stream_bridge_test.cpp LIBS vergence_emulator_bridges LABELS hil)
vergence_add_gtest(hil_emulator_bootloader_test SOURCES bootloader_test.cpp LIBS vergence::emulator LABELS hil)
vergence_add_gtest(hil_emulator_can_bridge_test SOURCES can_bridge_test.cpp LIBS vergence_emulator_bridges LABELS hil)
vergence_add_gtest(hil_emulator_link_faults_test SOURCES link_faults_test.cpp LIBS vergence::emulator LABELS hil)
# vergence-hil as a user starts it: defaults that work from any folder, serving until stopped.
if(TARGET vergence-hil)
  vergence_add_gtest(hil_emulator_cli_test SOURCES cli_test.cpp LABELS hil TIMEOUT 300)
  target_compile_definitions(hil_emulator_cli_test
    PRIVATE VERGENCE_HIL_EXE="$<TARGET_FILE:vergence-hil>")
  add_dependencies(hil_emulator_cli_test vergence-hil)
endif()
