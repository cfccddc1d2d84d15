/* Memory map shared by the MPS2 AN386 (Cortex-M4F) and AN500 (Cortex-M7)
 * images under QEMU: code and constants in ZBT SSRAM1 at 0 (the "flash" of a
 * real part), data, heap and stack in SSRAM2/3 at 0x20000000 (its SRAM).
 * .data is linked to run in RAM and loaded behind the code; the start-up
 * code copies it (QEMU loads each segment at its load address). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(rr_board_reset)
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 64K;
HEAP_SIZE = DEFINED(HEAP_SIZE) ? HEAP_SIZE : 256K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        KEEP(*(.init)) KEEP(*(.fini))
        *(.rodata .rodata.*)
        . = ALIGN(4);
        __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
        __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
        __fini_array_start = .; KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) __fini_array_end = .;
    } > FLASH
    .ARM.extab : { *(.ARM.extab*) } > FLASH
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx*) __exidx_end = .; } > FLASH
    . = ALIGN(4);
    __data_load = .;
    .data : AT(__data_load)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM
    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss .bss.*) *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM
    /* newlib's sbrk grows from "end" towards the stack pointer: the heap
     * (semihosting FILE buffers) has its own region below the stack, so the
     * painted stack region measures the stack alone (rr_board_stack_used). */
    . = ALIGN(8);
    end = .;
    __end__ = .;
    .heap (NOLOAD) : { __heap_start = .; . += HEAP_SIZE; __heap_end = .; } > RAM
    .stack (NOLOAD) : { . = ALIGN(8); __stack_bottom = .; . += STACK_SIZE; __stack_top = .; } > RAM
}
