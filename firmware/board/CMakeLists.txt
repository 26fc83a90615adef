# One folder per board; the head controller's is the STM32F405.
vergence_add_subdirectories(stm32f405)
