# firmware/: core and the bootloader's logic (portable, also built for the host: the emulator
# runs both), board/<board> and the images (cross only).
vergence_add_subdirectories(core)
if(CMAKE_CROSSCOMPILING)
  vergence_add_subdirectories(board)
endif()
vergence_add_subdirectories(boot)

# The head controller's flash map (vergence/board/flash_layout.hpp: constexpr only, no registers)
# for host code that stands in for the board: the emulator's bootloader uses the same slot.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(vergence_stm32f405_layout INTERFACE)
  add_library(vergence::stm32f405_layout ALIAS vergence_stm32f405_layout)
  target_include_directories(vergence_stm32f405_layout
    INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/board/stm32f405/include)
  target_link_libraries(vergence_stm32f405_layout INTERFACE vergence::headlink)
endif()
