# The bootloader: its portable logic (vergence_boot_logic: the updater and the headlink server,
# also built for the host, where the HIL emulator runs it and tests/firmware/boot tests it) and,
# in cross builds, the STM32F405 bootloader image.
add_library(vergence_boot_logic STATIC src/updater.cpp src/server.cpp)
add_library(vergence::boot_logic ALIAS vergence_boot_logic)
target_include_directories(vergence_boot_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_boot_logic PUBLIC vergence::headlink)
target_compile_features(vergence_boot_logic PUBLIC cxx_std_20)
vergence_warnings(vergence_boot_logic)
target_compile_options(vergence_boot_logic PRIVATE ${VERGENCE_BOARD_OPT})

if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

vergence_add_image(bootloader
  SOURCES src/main.cpp
  LIBS vergence_boot_logic
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/boot.ld
  FLASH_BUDGET 32768
  RAM_BUDGET 131072)
