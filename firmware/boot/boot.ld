/* The bootloader: the first 32 KiB of flash. It uses all of SRAM but the boot request. */
INCLUDE layout.ld
ENTRY(Reset_Handler)

MEMORY
{
  CODE (rx)   : ORIGIN = 0x08000000, LENGTH = 32K
  NOINIT (rw) : ORIGIN = 0x20000000, LENGTH = 16
  RAM (rwx)   : ORIGIN = 0x20000010, LENGTH = 128K - 16
}

STACK_BYTES = 8K;

INCLUDE sections.ld

ASSERT(ORIGIN(CODE) == BOOT_BASE && LENGTH(CODE) == BOOT_BYTES, "boot.ld and layout.ld disagree")
