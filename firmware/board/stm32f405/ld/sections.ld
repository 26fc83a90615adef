/* Output sections shared by the application (app.ld) and the bootloader (boot.ld). The caller
 * defines the regions CODE (vector table, code, constants, .data load image), RAM (data, bss,
 * stack) and NOINIT (the boot request), and STACK_BYTES. */
SECTIONS
{
  .isr_vector : ALIGN(512)
  {
    KEEP(*(.isr_vector))
  } > CODE

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE

  _sidata = LOADADDR(.data);
  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > CODE
  /* End of everything loaded into flash, word aligned: the end of the image payload. */
  _image_end = LOADADDR(.data) + SIZEOF(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  /* The stack is reserved inside RAM so that the linker refuses an image whose data, bss and
   * stack do not fit together. It grows down from _estack. */
  .stack (NOLOAD) : ALIGN(8)
  {
    . = . + STACK_BYTES;
    . = ALIGN(8);
    _estack = .;
  } > RAM

  .boot_request (NOLOAD) :
  {
    KEEP(*(.boot_request))
  } > NOINIT

  /* No heap: nothing provides _sbrk, so a stray malloc or new fails to link. */
  /DISCARD/ : { *(.comment) *(.note*) }
}
