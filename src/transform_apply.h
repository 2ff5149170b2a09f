/* A 4x4 matrix applied to a point or a direction (mbc_mat4_apply and
 * _apply_dir in transform.c), inlined where the renderer transforms every
 * vertex of a frame (render_clip.c: no call a vertex). */
#ifndef MBC_TRANSFORM_APPLY_H
#define MBC_TRANSFORM_APPLY_H

#include "mbc/fixed.h"
#include "mbc/transform.h"

/* Row i of m times (p, w), Q16. */
#if defined(__GNUC__)
__attribute__((always_inline)) /* -Os would call it */
#endif
static inline mbc_q16_t mbc_apply_row(const mbc_q16_t m[4], int32_t x, int32_t y, int32_t z, int w)
{
    int64_t acc = (int64_t)m[0] * x + (int64_t)m[1] * y + (int64_t)m[2] * z;
    return mbc_sat32(mbc_shr_round64(acc, 16) + (w ? m[3] : 0));
}

/* out = m (p, w): the rows written out (-Os kept a three-pass loop around a
 * call; M4 -8 K instructions a frame for +156 B) */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void mbc_apply(const mbc_mat4 *m, const mbc_q16_t p[3], mbc_q16_t out[3], int w)
{
    const int32_t x = p[0], y = p[1], z = p[2];
    const mbc_q16_t r0 = mbc_apply_row(m->m[0], x, y, z, w), r1 = mbc_apply_row(m->m[1], x, y, z, w);
    const mbc_q16_t r2 = mbc_apply_row(m->m[2], x, y, z, w);
    out[0] = r0;
    out[1] = r1;
    out[2] = r2;
}

#endif
