/* The application image: its header area at the start of the application slot, then the
 * vector table and everything else. Regions are sized to the budgets (128 KiB flash including
 * the header area, 64 KiB RAM including the stack), so exceeding one fails the link. */
INCLUDE layout.ld
ENTRY(Reset_Handler)

MEMORY
{
  HEADER (r)  : ORIGIN = 0x08010000, LENGTH = 512
  CODE (rx)   : ORIGIN = 0x08010200, LENGTH = 128K - 512
  NOINIT (rw) : ORIGIN = 0x20000000, LENGTH = 16
  RAM (rwx)   : ORIGIN = 0x20000010, LENGTH = 64K - 16
}

STACK_BYTES = 8K;

SECTIONS
{
  /* Filled by the stamping step after the link (headlink/image.hpp). */
  .image_header :
  {
    KEEP(*(.image_header))
  } > HEADER
}
INCLUDE sections.ld

ASSERT(ORIGIN(HEADER) == APP_SLOT_BASE, "app.ld and layout.ld disagree on the slot")
ASSERT(ORIGIN(CODE) == APP_SLOT_BASE + APP_HEADER_BYTES, "vector table not after the header")
ASSERT(LENGTH(HEADER) + LENGTH(CODE) == APP_FLASH_BUDGET, "flash region is not the budget")
ASSERT(LENGTH(NOINIT) + LENGTH(RAM) == APP_RAM_BUDGET, "RAM region is not the budget")
ASSERT(SIZEOF(.image_header) == APP_HEADER_BYTES, "image header area must be 512 bytes")
