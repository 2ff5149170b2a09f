/* Sampling profiler of the firmware (make fw-profile, docs/porting.md): a
 * SysTick interrupt every FW_PROF_PERIOD ticks (40 instructions a tick under
 * QEMU -icount shift=0) records the interrupted program counter in a
 * histogram of 16-byte code slots; fw_profile_dump() prints the slots that
 * were hit, and scripts/fw_profile.py sums them per function. Linked only
 * into fw-profile.elf, never into the firmware the budgets are checked on. */
#include <stdint.h>

#include "semihost.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define FW_PROF_PERIOD 25u          /* ticks: a sample every 1,000 instructions */
#define FW_PROF_SLOTS 16384u        /* 16-byte slots: the first 256 KB of flash */

static uint16_t hist[FW_PROF_SLOTS];
static uint32_t outside;

void fw_profile_sample(const uint32_t *frame);
void fw_profile_sample(const uint32_t *frame)
{
    uint32_t slot = frame[6] >> 4;  /* stacked PC: r0-r3, r12, lr, pc, xpsr */
    if (slot < FW_PROF_SLOTS && hist[slot] != 0xFFFFu)
        hist[slot]++;
    else
        outside++;
}

/* The exception frame is on the main stack (the firmware never uses PSP). */
void SysTick_Handler(void) __attribute__((naked));
void SysTick_Handler(void)
{
    __asm__ volatile("mrs r0, msp\n\tb fw_profile_sample\n");
}

void fw_profile_start(void);
void fw_profile_start(void)
{
    SYST_RVR = FW_PROF_PERIOD - 1u;
    SYST_CVR = 0;
    SYST_CSR = 7u;                   /* enable, interrupt, processor clock */
}

void fw_profile_dump(void);
void fw_profile_dump(void)
{
    uint32_t i;
    SYST_CSR = 0;
    for (i = 0; i < FW_PROF_SLOTS; i++)
        if (hist[i]) {
            sh_puts("prof ");
            sh_put_hex32(i << 4);
            sh_puts(" ");
            sh_put_u32(hist[i]);
            sh_puts("\n");
        }
    sh_puts("prof-outside ");
    sh_put_u32(outside);
    sh_puts("\n");
}
