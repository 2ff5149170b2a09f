/* Vertex normals of the animation engine's deformed mesh (docs/animation.md):
 * area-weighted sums of the faces' cross products in int32, normalised to
 * Q2.14. Its own file so that the firmware builds this loop for speed
 * (ports/cortex-m/cortex-m.mk: FW_OPT_anim_normals). */
#include <string.h>

#include "anim_internal.h"
#include "div64.h"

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

/* The low word of c / 2^s (c = the exact value plus half), s < 32: the
 * sums are exact modulo 2^32 and their true values fit. Only the low words
 * of the shifted value are formed: 32-bit shifts instead of a 64-bit one. */
#if MBC_DIV64_USE_SOFT
#define FACE_LOW(c, s)                                                                              \
    (((uint32_t)(uint64_t)(c) >> (s)) | ((uint32_t)((uint64_t)(c) >> 32) << 1 << (31 - (s))))
#else
#define FACE_LOW(c, s) ((uint32_t)((uint64_t)(c) >> (s)))  /* the same low word */
#endif

/* q[0..2] += (cx, cy, cz) modulo 2^32 */
#define ACC_ADD(q, cx, cy, cz)                                                                     \
    do {                                                                                           \
        int32_t *q_ = (q);                                                                         \
        q_[0] = (int32_t)((uint32_t)q_[0] + (cx));                                                 \
        q_[1] = (int32_t)((uint32_t)q_[1] + (cy));                                                 \
        q_[2] = (int32_t)((uint32_t)q_[2] + (cz));                                                 \
    } while (0)

/* One face's cross product, rounded to 2^-s of itself, added to its
 * corners' sums i0, i1, i2 (vertex indices). Each component is half +
 * a b + c (-d), a multiply-accumulate chain (two SMLALs on Cortex-M) summed
 * modulo 2^64 (the exact value fits but for edges of positions 2^31 apart,
 * where a signed sum could overflow), of which FACE_LOW takes the low word
 * of the shift; -d is formed modulo 2^32, which differs from the exact
 * negation only for d = -2^31 (such edges again: meaningless normals either
 * way, never undefined behaviour). */
#if defined(__GNUC__)
__attribute__((always_inline)) /* -Os would call it: once a face */
#endif
static inline void add_face(const mbc_q16_t *p, int32_t *acc, uint32_t i0, uint32_t i1, uint32_t i2,
                            int s, uint32_t half)
{
    const mbc_q16_t *p0 = p + 3u * i0, *p1 = p + 3u * i1, *p2 = p + 3u * i2;
    const int32_t e1x = EDGE(p1[0], p0[0]), e1y = EDGE(p1[1], p0[1]), e1z = EDGE(p1[2], p0[2]);
    const int32_t e2x = EDGE(p2[0], p0[0]), e2y = EDGE(p2[1], p0[1]), e2z = EDGE(p2[2], p0[2]);
    const int32_t n2x = EDGE(p0[0], p2[0]), n2y = EDGE(p0[1], p2[1]), n2z = EDGE(p0[2], p2[2]);
    uint64_t c;
    uint32_t cx, cy, cz;
    c = half;
    c += (uint64_t)((int64_t)e1y * e2z);
    c += (uint64_t)((int64_t)e1z * n2y);
    cx = FACE_LOW(c, s);
    c = half;
    c += (uint64_t)((int64_t)e1z * e2x);
    c += (uint64_t)((int64_t)e1x * n2z);
    cy = FACE_LOW(c, s);
    c = half;
    c += (uint64_t)((int64_t)e1x * e2y);
    c += (uint64_t)((int64_t)e1y * n2x);
    cz = FACE_LOW(c, s);
    /* written out: -Os keeps a three-pass loop (M4 -10 K a frame) */
    ACC_ADD(acc + 3u * i0, cx, cy, cz);
    ACC_ADD(acc + 3u * i1, cx, cy, cz);
    ACC_ADD(acc + 3u * i2, cx, cy, cz);
}

/* Faces [t, end) of a triangle table (3 indices a face). */
#if defined(__GNUC__)
__attribute__((noinline)) /* one copy of the loop for both tables */
#endif
static void add_faces(const mbc_q16_t *p, int32_t *acc, const uint16_t *t, const uint16_t *end, int s,
                      uint32_t half)
{
    for (; t != end; t += 3)
        add_face(p, acc, t[0], t[1], t[2], s, half);
}

/* Vertex normal = normalised sum of the adjacent faces' cross products
 * (area-weighted), to Q2.14. Each face's cross product (exact, 64 bits) is
 * rounded to 2^-s of itself (normal_shift) so that the sums are int32: 12
 * bytes a vertex instead of 24, and 32-bit adds. For the generic head s is
 * 11, leaving its smallest face about 9 bits and the sums more than the 15
 * the normalisation keeps. A vertex that extreme AU vectors pushed far
 * outside gets a meaningless normal, never an overflow: edges and sums wrap. */
void anim_compute_normals(mbc_anim *a)
{
    const mbc_q16_t *p = anim_pos(a);
    int32_t *acc = anim_nacc(a);
    int16_t *n = anim_norm(a);
    const int s = normal_shift(a);
    const uint32_t half = s > 0 ? (uint32_t)1 << (s - 1) : 0;
    /* the model's triangle table read in place where it can be (aligned,
     * little-endian), else copied a triangle at a time: one loop */
    const uint16_t *tris = mbc_model_triangles_in_place(&a->model);
    const uint32_t nt = a->model.triangle_count;
    uint32_t i, t;
    memset(acc, 0, 3 * sizeof *acc * a->vertex_count);
    if (tris) {
        add_faces(p, acc, tris, tris + 3u * nt, s, half);
    } else {
        for (t = 0; t < nt; t++) {
            uint16_t v[3];
            mbc_model_triangle(&a->model, t, v);
            add_faces(p, acc, v, v + 3, s, half);
        }
    }
    /* in place: normal i (6 bytes at 6 i) lands on accumulators already read */
    for (i = 0; i < a->vertex_count; i++)
        normalise_q14(acc[3 * i], acc[3 * i + 1], acc[3 * i + 2], n + 3 * i);
}

