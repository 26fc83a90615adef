# Processor-in-the-loop tests (label pil): the cross-built image in QEMU netduinoplus2, the
# plant on the host, guest instructions per servo tick counted by our own TCG plugin.
# The images come from the firmware preset's build tree: scripts/test builds it first.
set(VERGENCE_FIRMWARE_DIR "${PROJECT_SOURCE_DIR}/build/firmware" CACHE PATH
    "Build directory of the firmware preset (bootloader.elf, head-controller-pil.elf/.bin)")

find_program(VERGENCE_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT VERGENCE_QEMU_SYSTEM_ARM)
  message(WARNING "tests/pil: qemu-system-arm not found (scripts/setup installs it); PIL tests not registered")
  return()
endif()

if(NOT EXISTS ${PROJECT_SOURCE_DIR}/firmware/core/include/vergence/fw/dispatcher.hpp)
  message(STATUS "tests/pil: the firmware core dispatcher is not there yet; PIL tests not registered")
  return()
endif()

# The plugin: a shared object loaded by QEMU, built with the host C compiler.
add_library(vergence_insn_counter MODULE insn_counter.c)
target_compile_options(vergence_insn_counter PRIVATE -Wall -Wextra -Werror -fvisibility=hidden)
set_target_properties(vergence_insn_counter PROPERTIES PREFIX "lib")

vergence_add_gtest(pil_test
  SOURCES pil_test.cpp qemu_target.cpp
  LIBS vergence::fw_core vergence::headlink
  LABELS pil
  TIMEOUT 600)
add_dependencies(pil_test vergence_insn_counter)
target_compile_definitions(pil_test PRIVATE
  VERGENCE_FIRMWARE_DIR="${VERGENCE_FIRMWARE_DIR}"
  VERGENCE_PIL_PLUGIN="$<TARGET_FILE:vergence_insn_counter>"
  VERGENCE_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  VERGENCE_VERSION_MINOR=${PROJECT_VERSION_MINOR})
