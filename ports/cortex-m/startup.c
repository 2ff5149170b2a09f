/* Cortex-M start-up for the QEMU MPS2 boards: vector table, .data copy,
 * .bss clear, stack painting (for the high-water mark), then main(). */
#include <stdint.h>

#include "semihost.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;
extern uint32_t __stack_limit, __stack_top;
int main(void);
void Reset_Handler(void);
void Fault_Handler(void);
/* SysTick raises no interrupt in the firmware; the profiler (profile.c) has one */
void SysTick_Handler(void) __attribute__((weak, alias("Fault_Handler")));

#define STACK_PAINT 0x5afe5afeu

__attribute__((section(".vectors"), used))
static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top, Reset_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler, SysTick_Handler
};

void Reset_Handler(void)
{
    uint32_t *src = &__data_load, *dst = &__data_start, *sp;
    while (dst < &__data_end)
        *dst++ = *src++;
    for (dst = &__bss_start; dst < &__bss_end; dst++)
        *dst = 0;
    /* paint the stack below the current frame so its high-water mark can be read */
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (dst = &__stack_limit; dst < sp - 16; dst++)
        *dst = STACK_PAINT;
    sh_exit(main());
}

void Fault_Handler(void)
{
    sh_puts("FAULT\n");
    sh_exit(99);
}

/* Bytes of stack ever used: the painted words that were overwritten. */
uint32_t fw_stack_used(void);
uint32_t fw_stack_used(void)
{
    const uint32_t *p = &__stack_limit;
    while (p < &__stack_top && *p == STACK_PAINT)
        p++;
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)p);
}
