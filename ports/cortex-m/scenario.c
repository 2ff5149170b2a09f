/* Firmware workload: the generic head from the flash array, every FEP in
 * turn with a head turn, FW_FRAMES frames, a CRC of each frame's output. */
#include "scenario.h"

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "crc32.h"
#include "generic_head_model.h"

#define FW_ANIM_BYTES 40960u
static uint64_t anim_mem[FW_ANIM_BYTES / 8];   /* 8-byte aligned */

/* CRC over the deformed positions and normals, little-endian bytes. */
static uint32_t frame_crc(const mbc_anim *a, uint32_t nv)
{
    const mbc_q16_t *p = mbc_anim_positions(a);
    const int16_t *n = mbc_anim_normals_q14(a);
    uint32_t crc = 0, i;
    for (i = 0; i < 3 * nv; i++) {
        uint8_t b[6];
        uint32_t v = (uint32_t)p[i];
        uint16_t w = (uint16_t)n[i];
        b[0] = (uint8_t)v; b[1] = (uint8_t)(v >> 8); b[2] = (uint8_t)(v >> 16); b[3] = (uint8_t)(v >> 24);
        b[4] = (uint8_t)w; b[5] = (uint8_t)(w >> 8);
        crc = mbc_crc32(crc, b, 6);
    }
    return crc;
}

int fw_scenario_run(const fw_platform *p)
{
    mbc_model m;
    mbc_anim *a = (mbc_anim *)(void *)anim_mem;
    mbc_motion_event turn;
    uint32_t f, i;
    int err = mbc_model_load(&m, mbc_model_generic_head, mbc_model_generic_head_size, 0);
    if (err != MBC_OK)
        return err;
    if (mbc_anim_size(m.vertex_count, m.triangle_count) > sizeof anim_mem)
        return MBC_ESMALL;
    if ((err = mbc_anim_init(a, sizeof anim_mem, &m, 25)) != MBC_OK)
        return err;
    for (i = 0; i < m.fep_count; i++) {
        mbc_face_event e = { 0, 200, 100, MBC_FACE_FEP, 0, 0, 80 * 65536 };
        e.start_ms = 300 * i;
        e.index = (uint16_t)i;
        mbc_anim_push_face(a, &e);
    }
    mbc_pose_identity(&turn.from);
    mbc_pose_identity(&turn.to);
    turn.start_ms = 0;
    turn.duration_ms = 1500;
    turn.mask = MBC_MOTION_ROT_Y;
    turn.from.rot[1] = -3641;
    turn.to.rot[1] = 3641;
    mbc_anim_push_motion(a, &turn);
    for (f = 1; f <= FW_FRAMES; f++) {
        uint32_t t0 = p->instructions ? p->instructions(p->ctx) : 0, t1;
        mbc_anim_step(a);
        mbc_anim_deform(a);
        t1 = p->instructions ? p->instructions(p->ctx) : 0;
        p->frame_done(p->ctx, f, frame_crc(a, m.vertex_count), t1 - t0);
    }
    return MBC_OK;
}
