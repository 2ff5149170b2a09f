/* Mesh deformation of the animation engine: AU displacements (eq 6.3-6.5)
 * spread by the packer's eq 4.1 influence lists, the jaw rotation driven
 * by AU26, and the vertex normals the renderer lights with. */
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

static int bit_length32(uint32_t v)
{
    return v ? 32 - mbc_clz32(v) : 0;
}

/* Unit vector of (x, y, z) in Q2.14: the vector is scaled to below 2^15
 * first, so that the length and the divisions stay in 32 bits (SDIV on
 * Cortex-M) while keeping 15 significant bits of the largest component. */
static void normalise_q14(int32_t x, int32_t y, int32_t z, int16_t *out)
{
    uint32_t m = mbc_uabs32(x) | mbc_uabs32(y) | mbc_uabs32(z);
    uint32_t len;
    /* the smallest shift that brings m below 2^15: its bit length - 15 */
    int bits = bit_length32(m);
    int sh = bits > 15 ? bits - 15 : 0;
    x >>= sh;
    y >>= sh;
    z >>= sh;
    len = mbc_isqrt32((uint32_t)(x * x) + (uint32_t)(y * y) + (uint32_t)(z * z));
    if (len == 0) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    out[0] = (int16_t)((x * 16384 + (x >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
    out[1] = (int16_t)((y * 16384 + (y >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
    out[2] = (int16_t)((z * 16384 + (z >= 0 ? 1 : -1) * (int32_t)(len / 2)) / (int32_t)len);
}

/* a - b modulo 2^32 (no signed overflow for positions AU vectors pushed
 * far out) */
#define EDGE(a, b) ((int32_t)((uint32_t)(a) - (uint32_t)(b)))

/* Right shift of the face cross products that keeps every vertex's sum in
 * int32. With every coordinate within 2^b of the model's centre (b from the
 * OR of the distances' magnitudes: a few instructions a coordinate, a third
 * of a bounding box's; the centre is the texture sphere's, so any mesh
 * worth rendering lies around it), an edge component is at most 2^(b+1), a
 * cross product component 2^(2b+3), rounded down by 2^s; a vertex sums at
 * most max_faces F of them: sum < 2^(bitlen(F) + 2b + 3 - s) <= 2^31. A
 * function of the current positions only, so any receiver and any history
 * give the same normals. */
static int normal_shift(const mbc_anim *a)
{
    const mbc_q16_t *p = anim_pos((mbc_anim *)a);
    mbc_q16_t o[3];
    uint32_t i, m = 0;
    int s;
    mbc_model_centre(&a->model, o);
    for (i = 0; i < 3 * a->vertex_count; i += 3) {
        int32_t dx = EDGE(p[i], o[0]), dy = EDGE(p[i + 1], o[1]), dz = EDGE(p[i + 2], o[2]);
        /* d ^ (d >> 31) is |d| - 1 for d < 0: |d| <= 2^bitlen(m) either way */
        m |= (uint32_t)(dx ^ (dx >> 31)) | (uint32_t)(dy ^ (dy >> 31)) | (uint32_t)(dz ^ (dz >> 31));
    }
    s = bit_length32(a->max_faces) + 2 * bit_length32(m) + 3 - 31;
    /* beyond 31 the positions span more than 2^30 (AU vectors far outside
     * the model's range): the sums wrap, the normals are meaningless */
    return s < 0 ? 0 : s > 31 ? 31 : s;
}

/* c / 2^s rounded half up, as int32 (modulo 2^32: the sums are exact
 * there and their true values fit); half = 2^s / 2, s < 32. Only the low
 * words of the shifted value are formed: 32-bit shifts instead of a 64-bit
 * one. */
#if MBC_DIV64_USE_SOFT
#define FACE_ROUND(c, s, half)                                                                      \
    (((uint32_t)((uint64_t)(c) + (half)) >> (s)) |                                                  \
     ((uint32_t)(((uint64_t)(c) + (half)) >> 32) << 1 << (31 - (s))))
#else
#define FACE_ROUND(c, s, half) ((uint32_t)(((uint64_t)(c) + (half)) >> (s)))  /* the same low word */
#endif

/* q[0..2] += (cx, cy, cz) modulo 2^32 */
#define ACC_ADD(q, cx, cy, cz)                                                                     \
    do {                                                                                           \
        int32_t *q_ = (q);                                                                         \
        q_[0] = (int32_t)((uint32_t)q_[0] + (cx));                                                 \
        q_[1] = (int32_t)((uint32_t)q_[1] + (cy));                                                 \
        q_[2] = (int32_t)((uint32_t)q_[2] + (cz));                                                 \
    } while (0)

/* Vertex normal = normalised sum of the adjacent faces' cross products
 * (area-weighted), to Q2.14. Each face's cross product (exact, int64) is
 * rounded to 2^-s of itself (normal_shift) so that the sums are int32: 12
 * bytes a vertex instead of 24, and 32-bit adds. For the generic head s is
 * 11, leaving its smallest face about 9 bits and the sums more than the 15
 * the normalisation keeps. A vertex that extreme AU vectors pushed far
 * outside gets a meaningless normal, never an overflow: edges and sums wrap. */
static void compute_normals(mbc_anim *a)
{
    const mbc_q16_t *p = anim_pos(a);
    int32_t *acc = anim_nacc(a);
    int16_t *n = anim_norm(a);
    int s = normal_shift(a);
    uint64_t half = s > 0 ? (uint64_t)1 << (s - 1) : 0;
    /* the model's triangle table read in place where it can be (aligned,
     * little-endian: one load an index instead of a call a triangle) */
    const uint16_t *tris = mbc_model_triangles_in_place(&a->model);
    uint32_t i, t;
    memset(acc, 0, 3 * sizeof *acc * a->vertex_count);
    for (t = 0; t < a->model.triangle_count; t++) {
        uint16_t v[3];
        const mbc_q16_t *p0, *p1, *p2;
        int32_t e1x, e1y, e1z, e2x, e2y, e2z;
        uint32_t cx, cy, cz;
        if (tris) {
            v[0] = tris[3u * t];
            v[1] = tris[3u * t + 1u];
            v[2] = tris[3u * t + 2u];
        } else {
            mbc_model_triangle(&a->model, t, v);
        }
        p0 = p + 3u * v[0];
        p1 = p + 3u * v[1];
        p2 = p + 3u * v[2];
        e1x = EDGE(p1[0], p0[0]); e1y = EDGE(p1[1], p0[1]); e1z = EDGE(p1[2], p0[2]);
        e2x = EDGE(p2[0], p0[0]); e2y = EDGE(p2[1], p0[1]); e2z = EDGE(p2[2], p0[2]);
        cx = FACE_ROUND((int64_t)e1y * e2z - (int64_t)e1z * e2y, s, half);
        cy = FACE_ROUND((int64_t)e1z * e2x - (int64_t)e1x * e2z, s, half);
        cz = FACE_ROUND((int64_t)e1x * e2y - (int64_t)e1y * e2x, s, half);
        /* written out: -Os keeps a three-pass loop (M4 -10 K a frame) */
        ACC_ADD(acc + 3u * v[0], cx, cy, cz);
        ACC_ADD(acc + 3u * v[1], cx, cy, cz);
        ACC_ADD(acc + 3u * v[2], cx, cy, cz);
    }
    /* in place: normal i (6 bytes at 6 i) lands on accumulators already read */
    for (i = 0; i < a->vertex_count; i++)
        normalise_q14(acc[3 * i], acc[3 * i + 1], acc[3 * i + 2], n + 3 * i);
}

void mbc_anim_deform(mbc_anim *a)
{
    const mbc_q16_t *rest = anim_rest(a);
    mbc_q16_t *pos = anim_pos(a);
    memcpy(pos, rest, 3 * sizeof *pos * a->vertex_count);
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
