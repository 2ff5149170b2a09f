/* Host build of the firmware scenario: the same code and the same output
 * lines (without instruction counts) for the bit-exactness comparison. */
#include <stdio.h>

#include "scenario.h"
#include "mbc/error.h"

static void frame_done(void *ctx, uint32_t frame, uint32_t crc, uint32_t instr)
{
    (void)ctx;
    (void)instr;
    printf("frame %u crc %08x\n", (unsigned)frame, (unsigned)crc);
}

int main(void)
{
    fw_platform p = { frame_done, NULL, NULL };
    int err = fw_scenario_run(&p);
    printf("result %s\n", err == MBC_OK ? "ok" : mbc_strerror(err));
    return err == MBC_OK ? 0 : 1;
}
