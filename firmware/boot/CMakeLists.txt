# The bootloader: portable update logic (vergence_boot_logic, also compiled by the host tests
# in tests/firmware/boot) and the STM32F405 bootloader image. Cross builds only.
add_library(vergence_boot_logic STATIC src/updater.cpp)
add_library(vergence::boot_logic ALIAS vergence_boot_logic)
target_include_directories(vergence_boot_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vergence_boot_logic PUBLIC vergence::headlink)
target_compile_features(vergence_boot_logic PUBLIC cxx_std_20)
vergence_warnings(vergence_boot_logic)
target_compile_options(vergence_boot_logic PRIVATE ${VERGENCE_BOARD_OPT})

vergence_add_image(bootloader
  SOURCES src/main.cpp
  LIBS vergence_boot_logic
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/boot.ld
  FLASH_BUDGET 32768
  RAM_BUDGET 131072)
