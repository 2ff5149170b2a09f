/* Mesh deformation of the animation engine: AU displacements (eq 6.3-6.5)
 * spread by the packer's eq 4.1 influence lists and the jaw rotation driven
 * by AU26; then the vertex normals the renderer lights with
 * (anim_normals.c). */
#include <string.h>

#include "anim_internal.h"
#include "div64.h"

/* d w / 2^15 rounded half up, for a Q1.15 weight w <= 1.0 (the loader
 * checks it): |result| <= |d|, so it is an int32 (no saturation needed). */
static int32_t weigh_q15(int32_t d, uint16_t w)
{
    return (int32_t)mbc_shr_round64((int64_t)d * w, 15);
}

/* eq 6.3-6.5 with the rest mesh as the stationary pose: the effect vertex
 * moves by D (E - E_stat) / 100; each influence entry takes weight / 1.0 of
 * that move (eq 4.1 solved by the packer). */
static void apply_aus(mbc_anim *a)
{
    mbc_q16_t *pos = anim_pos(a);
    uint32_t i, k;
    for (i = 0; i < a->au_count; i++) {
        const anim_au *s = &anim_aus(a)[i];
        int64_t diff = (int64_t)s->cur_q16 - s->stat_q16;
        int32_t d[3];
        int c;
        if (diff == 0 || (int32_t)i == a->jaw_au)
            continue;
        for (c = 0; c < 3; c++) {
            int64_t n = (int64_t)s->rest_vec_q16[c] * diff;          /* Q32 percent */
            d[c] = (int32_t)((n >= 0 ? n + 50 * 65536 : n - 50 * 65536) / (100 * 65536));
        }
        for (k = 0; k < s->influence_count; k++) {
            uint16_t v, w;
            mbc_model_au_influence(&a->model, s->influence_first + k, &v, &w);
            for (c = 0; c < 3; c++) /* modulo 2^32: no overflow with extreme AU vectors */
                pos[3u * v + (uint32_t)c] =
                    (mbc_q16_t)((uint32_t)pos[3u * v + (uint32_t)c] + (uint32_t)weigh_q15(d[c], w));
        }
    }
}

/* Rodrigues: v' = v cos t + (a x v) sin t + a (a . v)(1 - cos t), v taken
 * from the pivot; a is a Q16.16 unit axis, sin/cos Q1.30. */
static void rotate_about_axis(const mbc_jaw_info *j, mbc_angle_t t, mbc_q16_t p[3])
{
    int64_t c = mbc_cos_q30(t), s = mbc_sin_q30(t);
    int64_t v[3], dot = 0;
    int k;
    for (k = 0; k < 3; k++) {
        v[k] = (int64_t)p[k] - j->pivot_q16[k];
        dot += (int64_t)j->axis_q16[k] * v[k];                   /* Q32 */
    }
    dot = mbc_shr_round64(dot, 16);
    for (k = 0; k < 3; k++) {
        /* (a x v)[k] from the next two components, cyclically: Q32 */
        int k1 = k == 2 ? 0 : k + 1, k2 = k == 0 ? 2 : k - 1;
        int64_t cr = (int64_t)j->axis_q16[k1] * v[k2] - (int64_t)j->axis_q16[k2] * v[k1];
        /* all terms in Q46 before the final shift: v Q16 * cos Q30, cross Q32 >> 16 * sin Q30 */
        int64_t term = v[k] * c + mbc_shr_round64(cr, 16) * s +
                       mbc_shr_round64((int64_t)j->axis_q16[k] * dot, 16) * (((int64_t)1 << 30) - c);
        p[k] = mbc_sat32(mbc_shr_round64(term, 30) + j->pivot_q16[k]);
    }
}

/* The jaw AU's extension (percent above stationary) is the fraction of the
 * maximum jaw angle; each jaw vertex rotates by its weight times that. */
static void apply_jaw(mbc_anim *a)
{
    mbc_q16_t *pos = anim_pos(a);
    const anim_au *s;
    int64_t pct, angle;
    uint32_t k;
    if (a->jaw_au < 0)
        return;
    s = &anim_aus(a)[a->jaw_au];
    pct = (int64_t)s->cur_q16 - s->stat_q16;
    if (pct == 0)
        return;
    /* degrees Q16 * percent Q16 / 100 -> Q32 degrees -> binary angle (65536 / 360) */
    angle = (int64_t)a->jaw.max_angle_deg_q16 * pct / 100;                 /* degrees Q32 */
    for (k = 0; k < a->jaw.vertex_count; k++) {
        uint16_t v, w;
        int64_t t;
        mbc_model_jaw_vertex(&a->model, k, &v, &w);
        t = (angle >> 15) * w;                                              /* degrees Q32 */
        /* opening the jaw moves the chin down: a positive rotation about the axis */
        rotate_about_axis(&a->jaw, (mbc_angle_t)mbc_shr_round64(t * 65536 / 360, 32), pos + 3u * v);
    }
}

void mbc_anim_deform(mbc_anim *a)
{
    const mbc_q16_t *rest = anim_rest(a);
    mbc_q16_t *pos = anim_pos(a);
    memcpy(pos, rest, 3 * sizeof *pos * a->vertex_count);
    apply_aus(a);
    apply_jaw(a);
    anim_compute_normals(a);
}

const mbc_q16_t *mbc_anim_positions(const mbc_anim *a)
{
    return anim_pos((mbc_anim *)a);
}

void *mbc_anim_scratch(mbc_anim *a, size_t *bytes)
{
    *bytes = 12u * a->vertex_count;
    return anim_pos(a);
}

const mbc_q16_t *mbc_anim_rest(const mbc_anim *a)
{
    return anim_rest((mbc_anim *)a);
}

const int16_t *mbc_anim_normals_q14(const mbc_anim *a)
{
    return anim_norm((mbc_anim *)a);
}
