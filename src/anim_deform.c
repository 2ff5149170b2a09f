/* Mesh deformation of the animation engine: AU displacements (eq 6.3-6.5)
 * spread by the packer's eq 4.1 influence lists, the jaw rotation driven
 * by AU26, and the vertex normals the renderer lights with. */
#include "anim_internal.h"
#include "div64.h"

static int32_t shr_round(int64_t v, unsigned n)
{
    return mbc_sat32(mbc_shr_round64(v, n));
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
                    (mbc_q16_t)((uint32_t)pos[3u * v + (uint32_t)c] + (uint32_t)shr_round((int64_t)d[c] * w, 15));
        }
    }
}

/* Rodrigues: v' = v cos t + (a x v) sin t + a (a . v)(1 - cos t), v taken
 * from the pivot; a is a Q16.16 unit axis, sin/cos Q1.30. */
static void rotate_about_axis(const mbc_jaw_info *j, mbc_angle_t t, mbc_q16_t p[3])
{
    int64_t c = mbc_cos_q30(t), s = mbc_sin_q30(t);
    int64_t v[3], ax[3], cr[3], dot;
    int k;
    for (k = 0; k < 3; k++) {
        v[k] = (int64_t)p[k] - j->pivot_q16[k];
        ax[k] = j->axis_q16[k];
    }
    cr[0] = ax[1] * v[2] - ax[2] * v[1];                         /* Q32 */
    cr[1] = ax[2] * v[0] - ax[0] * v[2];
    cr[2] = ax[0] * v[1] - ax[1] * v[0];
    dot = ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2];           /* Q32 */
    for (k = 0; k < 3; k++) {
        /* all terms in Q46 before the final shift: v Q16 * cos Q30, cross Q32 >> 16 * sin Q30 */
        int64_t term = v[k] * c + mbc_shr_round64(cr[k], 16) * s +
                       mbc_shr_round64(ax[k] * mbc_shr_round64(dot, 16), 16) * (((int64_t)1 << 30) - c);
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

/* Unit vector of (x, y, z) in Q2.14: the vector is scaled to below 2^15
 * first, so that the length and the divisions stay in 32 bits (SDIV on
 * Cortex-M) while keeping 15 significant bits of the largest component. */
static void normalise_q14(int64_t x64, int64_t y64, int64_t z64, int16_t *out)
{
    uint64_t m = (uint64_t)(x64 < 0 ? -x64 : x64) | (uint64_t)(y64 < 0 ? -y64 : y64) |
                 (uint64_t)(z64 < 0 ? -z64 : z64);
    int32_t x, y, z;
    uint32_t len, hi = (uint32_t)(m >> 32);
    /* the smallest shift that brings m below 2^15: its bit length - 15 */
    int bits = hi ? 64 - mbc_clz32(hi) : (uint32_t)m ? 32 - mbc_clz32((uint32_t)m) : 0;
    int sh = bits > 15 ? bits - 15 : 0;
    x = (int32_t)(x64 >> sh);
    y = (int32_t)(y64 >> sh);
    z = (int32_t)(z64 >> sh);
    len = mbc_isqrt32((uint32_t)(x * x) + (uint32_t)(y * y) + (uint32_t)(z * z));
    if (len == 0) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    out[0] = (int16_t)((x * 16384 + (x >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
    out[1] = (int16_t)((y * 16384 + (y >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
    out[2] = (int16_t)((z * 16384 + (z >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
}

/* Vertex normal = normalised sum of the adjacent faces' cross products
 * (area-weighted), to Q2.14. The sums are exact for coordinates within the
 * model's limit (|c| < 2^24: edges below 2^25, products below 2^51, and at
 * most ANIM_MAX_VALENCE faces a vertex keeps the sum inside int64). A
 * vertex that extreme AU vectors pushed far outside gets a meaningless
 * normal, never an overflow: edges and sums wrap (32x32->64 products). */
#define EDGE(a, b) ((int32_t)((uint32_t)(a) - (uint32_t)(b)))
static void compute_normals(mbc_anim *a)
{
    const mbc_q16_t *p = anim_pos(a);
    int64_t *acc = anim_nacc(a);
    int16_t *n = anim_norm(a);
    uint32_t i, t;
    for (i = 0; i < 3 * a->vertex_count; i++)
        acc[i] = 0;
    for (t = 0; t < a->model.triangle_count; t++) {
        uint16_t v[3];
        const mbc_q16_t *p0, *p1, *p2;
        int32_t e1x, e1y, e1z, e2x, e2y, e2z;
        int64_t cx, cy, cz;
        mbc_model_triangle(&a->model, t, v);
        p0 = p + 3u * v[0];
        p1 = p + 3u * v[1];
        p2 = p + 3u * v[2];
        e1x = EDGE(p1[0], p0[0]); e1y = EDGE(p1[1], p0[1]); e1z = EDGE(p1[2], p0[2]);
        e2x = EDGE(p2[0], p0[0]); e2y = EDGE(p2[1], p0[1]); e2z = EDGE(p2[2], p0[2]);
        cx = (int64_t)e1y * e2z - (int64_t)e1z * e2y;
        cy = (int64_t)e1z * e2x - (int64_t)e1x * e2z;
        cz = (int64_t)e1x * e2y - (int64_t)e1y * e2x;
        for (i = 0; i < 3; i++) {
            int64_t *q = acc + 3u * v[i];
            q[0] = (int64_t)((uint64_t)q[0] + (uint64_t)cx);
            q[1] = (int64_t)((uint64_t)q[1] + (uint64_t)cy);
            q[2] = (int64_t)((uint64_t)q[2] + (uint64_t)cz);
        }
    }
    /* in place: normal i (6 bytes at 6 i) lands on accumulators already read */
    for (i = 0; i < a->vertex_count; i++) {
        int64_t x = acc[3 * i], y = acc[3 * i + 1], z = acc[3 * i + 2];
        normalise_q14(x, y, z, n + 3 * i);
    }
}

void mbc_anim_deform(mbc_anim *a)
{
    const mbc_q16_t *rest = anim_rest(a);
    mbc_q16_t *pos = anim_pos(a);
    uint32_t i;
    for (i = 0; i < 3 * a->vertex_count; i++)
        pos[i] = rest[i];
    apply_aus(a);
    apply_jaw(a);
    compute_normals(a);
}

const mbc_q16_t *mbc_anim_positions(const mbc_anim *a)
{
    return anim_pos((mbc_anim *)a);
}

void *mbc_anim_scratch(mbc_anim *a, size_t *bytes)
{
    size_t off = anim_scratch_offset(a);
    *bytes = 24u * a->vertex_count - off;
    return (uint8_t *)(void *)a->vertex_data + off;
}

const mbc_q16_t *mbc_anim_rest(const mbc_anim *a)
{
    return anim_rest((mbc_anim *)a);
}

const int16_t *mbc_anim_normals_q14(const mbc_anim *a)
{
    return anim_norm((mbc_anim *)a);
}
