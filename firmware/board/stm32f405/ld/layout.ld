/* Flash and RAM layout of the head controller; the same numbers as
 * include/vergence/board/flash_layout.hpp (tests/firmware/board/flash_layout_test.cpp checks
 * that they agree). Included by app.ld and by the bootloader's boot.ld. */
BOOT_BASE        = 0x08000000;
BOOT_BYTES       = 32K;
PARAMS_A_BASE    = 0x08008000;
PARAMS_B_BASE    = 0x0800C000;
PARAMS_BYTES     = 16K;
APP_SLOT_BASE    = 0x08010000;
APP_SLOT_BYTES   = 192K;
APP_HEADER_BYTES = 512;
SRAM_BASE        = 0x20000000;
SRAM_BYTES       = 128K;
BOOT_REQUEST_BYTES = 16;
APP_FLASH_BUDGET = 128K;
APP_RAM_BUDGET   = 64K;
