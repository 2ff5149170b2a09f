/* Linker script for QEMU's MPS2 AN386 (Cortex-M4) and AN500 (Cortex-M7):
 * code at 0x00000000, RAM at 0x20000000. The regions are the firmware's
 * declared BUDGET, not the boards' sizes: the link fails when the firmware
 * outgrows them (FLASH_BUDGET, RAM_BUDGET and STACK_SIZE come from the
 * Makefile via --defsym). */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = FLASH_BUDGET
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = RAM_BUDGET
}

ENTRY(Reset_Handler)

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx*) } > FLASH

    __data_load = LOADADDR(.data);
    .data : {
        __data_start = .;
        *(.data*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH

    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) : {
        . = ALIGN(8);
        __stack_limit = .;
        . = . + STACK_SIZE;
        __stack_top = .;
    } > RAM

}
