/* Cortex-M firmware: runs the scenario, prints "frame N crc C instr I" per
 * frame over semihosting, then the stack high-water mark. Instructions are
 * counted with SysTick under QEMU -icount shift=0 (see docs/porting.md). */
#include <stdint.h>

#include "scenario.h"
#include "semihost.h"
#include "mbc/error.h"

uint32_t fw_stack_used(void);

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define ICOUNT_INSTR_PER_TICK 40u   /* QEMU -icount shift=0: measured, HINTS.md */

static uint32_t ticks_hi;

/* A 24-bit down-counter read as an up-counter; the scenario reads it often
 * enough (well under 2^24 ticks between reads) for wrap-around to be exact. */
static uint32_t instructions(void *ctx)
{
    static uint32_t last;
    uint32_t now = (0xFFFFFFu - SYST_CVR) & 0xFFFFFFu;
    (void)ctx;
    if (now < last)
        ticks_hi += 0x1000000u;
    last = now;
    return (ticks_hi + now) * ICOUNT_INSTR_PER_TICK;
}

static void frame_done(void *ctx, uint32_t frame, uint32_t crc, uint32_t instr)
{
    (void)ctx;
    sh_puts("frame ");
    sh_put_u32(frame);
    sh_puts(" crc ");
    sh_put_hex32(crc);
    sh_puts(" instr ");
    sh_put_u32(instr);
    sh_puts("\n");
}

#ifdef FW_PROFILE
void fw_profile_start(void);
void fw_profile_dump(void);
#endif

int main(void)
{
    fw_platform p = { frame_done, instructions, 0 };
    int err;
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u;                   /* enable, processor clock, no interrupt */
    sh_puts("scenario qcif\n");
#ifdef FW_PROFILE
    /* SysTick samples the program counter instead of counting: no
     * instruction counts in this build */
    p.instructions = 0;
    fw_profile_start();
#endif
    err = fw_scenario_run(&p);
#ifdef FW_PROFILE
    fw_profile_dump();
#endif
    sh_puts("stack ");
    sh_put_u32(fw_stack_used());
    sh_puts("\nresult ");
    sh_puts(err == MBC_OK ? "ok" : mbc_strerror(err));
    sh_puts("\n");
    return err == MBC_OK ? 0 : 1;
}
