# Vergence — active-vision robot: head-controller firmware, host application, headlink protocol
# and hardware-in-the-loop emulators. See docs/ and ../shared/design/ARCHITECTURE.md.
cmake_minimum_required(VERSION 3.25)
project(vergence VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VergenceWarnings)
include(VergenceSanitizers)
include(VergenceSubdirs)
include(VergenceDirections)

option(VERGENCE_FUZZ "Build only the libFuzzer targets (clang; the 'fuzz' preset)" OFF)
# OFF: the robot build. `vergence` without host/sim and without hil/ (no emulator, plant or world
# is configured, nor the tests, which need them): `run` works on a robot (--serial/--can/--usb)
# and says that the simulation was not built in.
option(VERGENCE_WITH_SIM "Build the simulated robot (host/sim) and hil/ into vergence, and the tests" ON)
set(VERGENCE_FUZZ_SECONDS 30 CACHE STRING "Seconds each libFuzzer target runs under ctest")
# A fixed seed makes the fuzz preset's runs repeatable, so a red CI can be reproduced and a
# green one is not luck. Explore with -DVERGENCE_FUZZ_SEED=0 (libFuzzer picks a random seed)
# and a longer VERGENCE_FUZZ_SECONDS; keep what it finds as seeds in tests/fuzz/corpus.
set(VERGENCE_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the fuzz preset's runs (0: random)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(CMAKE_CROSSCOMPILING)
  # The 'firmware' preset: the head-controller image and bootloader, nothing else.
  enable_language(ASM)
  add_subdirectory(protocol)
  add_subdirectory(firmware)
  return()
endif()

include(VergenceDeps)
include(VergenceTesting)
enable_testing()

set(_vergence_libs_all "")
if(VERGENCE_FUZZ)
  # The 'fuzz' preset: every library is instrumented for coverage and sanitized, but only the
  # fuzz targets (and what they link) are built.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(_vergence_libs_all EXCLUDE_FROM_ALL)
endif()

add_subdirectory(protocol ${_vergence_libs_all})
add_subdirectory(firmware ${_vergence_libs_all})
if(VERGENCE_WITH_SIM)
  add_subdirectory(hil ${_vergence_libs_all})
endif()
add_subdirectory(host ${_vergence_libs_all})
if(VERGENCE_WITH_SIM)
  add_subdirectory(tests)
else()
  message(STATUS "vergence: VERGENCE_WITH_SIM=OFF: no hil/, no host/sim, no tests (they need them)")
endif()

# The layout's directions, enforced (cmake/VergenceDirections.cmake): hil/ and protocol/ (its
# transports included) never depend on host/; protocol/ never depends on hil/; nothing under host/
# links hil/ but host/sim (the simulated robot and vehicles) and the `vergence` executable that
# links it — so the robot path (vergence::app_run, vergence::robot, vergence::scenario and
# everything below them) builds without hil; and no host library links host/app (the CLI and the
# wiring sit on top: the robot port is host/robot's, the scenario files host/scenario's).
vergence_forbid_links(FROM hil protocol TO host)
vergence_forbid_links(FROM protocol TO hil)
vergence_forbid_links(FROM host TO hil EXCEPT host/sim vergence)
vergence_forbid_links(FROM host TO host/app EXCEPT host/app)
