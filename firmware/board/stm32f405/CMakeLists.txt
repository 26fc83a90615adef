# The STM32F405 head controller: drivers (vergence_board_stm32f405), start-up code, and the
# images head-controller (production) and head-controller-pil (processor-in-the-loop variant).
# Cross builds only (firmware/CMakeLists.txt adds firmware/board when cross-compiling).

add_library(vergence_board_stm32f405 STATIC
  src/bxcan.cpp
  src/clock.cpp
  src/flash.cpp
  src/gpio.cpp
  src/iwdg.cpp
  src/link.cpp
  src/system.cpp
  src/systick.cpp
  src/timers.cpp
  src/usb_device.cpp
)
add_library(vergence::board_stm32f405 ALIAS vergence_board_stm32f405)
target_include_directories(vergence_board_stm32f405 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_board_stm32f405 PUBLIC vergence::headlink)
target_compile_features(vergence_board_stm32f405 PUBLIC cxx_std_20)
vergence_warnings(vergence_board_stm32f405)
# Drivers and images are optimised for size (the Release preset's -O3 is for the core's servo
# maths); the bootloader must fit its 32 KiB.
set(VERGENCE_BOARD_OPT -Os CACHE INTERNAL "")
target_compile_options(vergence_board_stm32f405 PRIVATE ${VERGENCE_BOARD_OPT})

# Start-up code as objects, so that the vector table is always linked.
add_library(vergence_board_startup OBJECT src/startup.cpp)
target_link_libraries(vergence_board_startup PUBLIC vergence_board_stm32f405)
vergence_warnings(vergence_board_startup)
target_compile_options(vergence_board_startup PRIVATE ${VERGENCE_BOARD_OPT})

set(VERGENCE_BOARD_LD_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ld CACHE INTERNAL "")
set(VERGENCE_BOARD_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# The host tool that stamps image headers (headlink/image.hpp), built with the host compiler.
find_program(VERGENCE_HOST_CXX NAMES c++ g++ clang++ REQUIRED)
set(VERGENCE_IMAGE_TOOL ${CMAKE_BINARY_DIR}/vergence-image-tool CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${VERGENCE_IMAGE_TOOL}
  COMMAND ${VERGENCE_HOST_CXX} -std=c++20 -O2 -Wall -Wextra -Werror
          -I${PROJECT_SOURCE_DIR}/protocol/include
          ${CMAKE_CURRENT_SOURCE_DIR}/tools/image_tool.cpp -o ${VERGENCE_IMAGE_TOOL}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/image_tool.cpp
          ${PROJECT_SOURCE_DIR}/protocol/include/headlink/image.hpp
          ${PROJECT_SOURCE_DIR}/protocol/include/headlink/sha256.hpp
          ${PROJECT_SOURCE_DIR}/protocol/include/headlink/crc.hpp
  COMMENT "Building the host image tool"
  VERBATIM)
add_custom_target(vergence_image_tool DEPENDS ${VERGENCE_IMAGE_TOOL})

include(${CMAKE_CURRENT_SOURCE_DIR}/image.cmake)

if(TARGET vergence::fw_core AND EXISTS ${PROJECT_SOURCE_DIR}/firmware/core/include/vergence/fw/dispatcher.hpp)
  set(app_sources src/main.cpp src/board_hal.cpp src/image_header.cpp)
  vergence_add_image(head-controller
    SOURCES ${app_sources}
    LIBS vergence::fw_core
    LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/ld/app.ld
    STAMP)
  # PIL: the same image with the plant channel on USART2 in place of the encoder/PWM hardware.
  vergence_add_image(head-controller-pil
    SOURCES ${app_sources} src/pil_plant.cpp
    LIBS vergence::fw_core
    DEFINITIONS VERGENCE_BOARD_PIL=1
    LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/ld/app.ld
    STAMP)
else()
  message(STATUS "board: the firmware core dispatcher is not there yet: only the bootloader is built")
endif()
