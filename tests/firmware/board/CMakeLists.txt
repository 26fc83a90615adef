# Host tests of the STM32F405 board's register-free logic: PLL and CAN bit timing, CAN filter
# words, USB descriptors, the byte ring, software quadrature, the flash layout (against the
# linker scripts), the PIL plant-frame parser and the watchdog timing.
set(board_include ${PROJECT_SOURCE_DIR}/firmware/board/stm32f405/include)

vergence_add_gtest(board_logic_test
  SOURCES clock_can_test.cpp usb_descriptors_test.cpp ring_quadrature_test.cpp flash_layout_test.cpp
          iwdg_test.cpp
  LIBS vergence::headlink)
target_include_directories(board_logic_test PRIVATE ${board_include})
