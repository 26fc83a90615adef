# vergence_emulator: a head controller without hardware — the firmware core's HAL bound to the
# plant, simulated flash, fault injection, the in-process link and the ground-truth log.
add_library(vergence_emulator
  src/bootloader.cpp
  src/core_firmware.cpp
  src/emulator.cpp
  src/faults.cpp
  src/flash.cpp
  src/ground_truth.cpp
  src/link.cpp
  src/plant_hal.cpp)
add_library(vergence::emulator ALIAS vergence_emulator)
target_include_directories(vergence_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_emulator
  PUBLIC vergence::plant vergence::fw_core vergence::boot_logic vergence::headlink
  PRIVATE vergence::stm32f405_layout yaml-cpp)
# The emulator's bootloader and stand-in image report the project's version.
target_compile_definitions(vergence_emulator PUBLIC
  VERGENCE_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  VERGENCE_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  VERGENCE_VERSION_PATCH=${PROJECT_VERSION_PATCH})
vergence_warnings(vergence_emulator)

# Serving headlink on real byte streams (pty, serial, FunctionFS) and on SocketCAN with the
# transports of protocol/transport.
add_library(vergence_emulator_bridges src/stream_bridge.cpp src/can_bridge.cpp)
target_include_directories(vergence_emulator_bridges PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_emulator_bridges PUBLIC vergence_emulator vergence::transport)
vergence_warnings(vergence_emulator_bridges)

add_executable(vergence-hil src/main.cpp)
target_link_libraries(vergence-hil PRIVATE vergence_emulator_bridges CLI11::CLI11)
# The default robot file is found from any working directory: $VERGENCE_CONFIG, else this.
target_compile_definitions(vergence-hil PRIVATE VERGENCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
vergence_warnings(vergence-hil)
