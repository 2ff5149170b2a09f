/* The firmware's workload, in portable C so that the host build runs the
 * very same code: decode the bitstream in flash, render every frame at
 * QCIF in bands and report a CRC-32 of each frame's pixels. Host and target must print
 * identical lines: that is the bit-exactness test. */
#ifndef MBC_FW_SCENARIO_H
#define MBC_FW_SCENARIO_H

#include <stdint.h>

typedef struct fw_platform {
    /* one line per frame: frame number, CRC of its output, instructions (0 if unknown) */
    void (*frame_done)(void *ctx, uint32_t frame, uint32_t crc, uint32_t instructions);
    /* instruction counter (monotonic, may wrap), or NULL */
    uint32_t (*instructions)(void *ctx);
    void *ctx;
} fw_platform;



/* MBC_OK or a negative MBC_E* code. */
int fw_scenario_run(const fw_platform *p);

#endif
