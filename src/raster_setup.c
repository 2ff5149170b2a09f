/* Triangle setup and exact edges (docs/rendering.md).
 *
 * Fill rule (the one OSMesa/llvmpipe applies to our row-down output, i.e.
 * D3D's top-left rule in OpenGL's y-up window coordinates): a pixel is
 * covered when its centre (x + 0.5, y + 0.5) lies inside the triangle; a
 * centre exactly on an edge is covered when the edge is a left edge or a
 * horizontal bottom edge. Rows: centre Y in (y_top, y_bottom]; columns:
 * centre X in [x_left(Y), x_right(Y)).
 *
 * Edges are walked exactly. An edge's x at a row centre, minus half a pixel,
 * is kept in Q16.48 pixels, rounded down at the start and stepped by a
 * rounded-down slope; the first column right of it is ceil() of it. With Q8
 * vertices the exact value has denominator 256 dy (dy in Q8), so it is
 * either an integer (a tie: rounding down keeps ceil() exact) or at least
 * 1 / (256 dy) pixel away from one, while the accumulated error stays below
 * (rows + 2) 2^-48 pixel, which is smaller for every edge inside the guard
 * band (dy < 2^21, rows < 2^13). So the columns are those of exact
 * arithmetic: shared edges split pixels exactly (no cracks, no double
 * writes), and a band starting mid-triangle sees the same pixels as the
 * whole frame (it starts an edge k slope steps from the edge's first row:
 * the same values; only edges steeper than 64 pixels a row, a few rows
 * tall, are positioned at the row exactly instead).
 *
 * Attributes are planes over pixel centres: U = u w and V = v w with 16 extra
 * fractional bits (_e16), depth and light in 32 bits in their own formats;
 * gradients come from one reciprocal of the area. Row values are exact
 * integer functions of the triangle and the row, so nothing depends on the
 * band a triangle is drawn in. */
#include <string.h>
#include "render_internal.h"

/* Built for size (-Os, the firmware), the three edge set-ups share one
 * copy (-1.5 KB of Thumb-2 for +0.4 % instructions a frame on the M4);
 * built for speed they are inlined. The four planes' gradients are inlined
 * either way (shared, they saved 0.5 KB for +0.7 %). */
#if defined(__OPTIMIZE_SIZE__)
#define R_SIZE_INLINE static
/* a cache entry's planes copied by assignment: ldm/stm, where -Os made
 * memcpy a loop of 8-byte steps (M4 -25 K instructions a frame); built for
 * speed, memcpy (gcc -O3 on x86-64: 6 K fewer than the assignment) */
#define R_COPY_PLANES(d, s) (*(d) = *(s))
#else
#define R_SIZE_INLINE R_ALWAYS_INLINE
#define R_COPY_PLANES(d, s) memcpy((d), (s), sizeof *(d))
#endif

/* |gradient| limit, e16 per pixel: 2^36 attribute units a pixel, 32 times
 * any attribute's whole range; only triangles thinner than 1/32 pixel
 * reach it. Bounds the products below (a gradient times an offset inside
 * the guard band never needs more than 63 bits). */
#define GMAX ((int64_t)1 << 52)
#define F48 ((int64_t)1 << 48)

/* floor(a / b), 0 < b < 2^32 */
static inline int64_t floordiv64(int64_t a, int64_t b)
{
    int64_t q = mbc_sdiv64(a, b);
    return a - q * b < 0 ? q - 1 : q;
}

/* An edge with slope ed->dx (Q48, rounded down) from (xa, ya), positioned
 * at a row after its first (a band starting mid-edge): k steps of the slope
 * from the first row, the very value the whole frame reaches (|k slope|
 * stays within the edge's width, < 2^14 pixels). */
static void edge_later_row(r_edge *ed, int32_t xa, int32_t ya, int32_t row)
{
    const int32_t first = ((ya - R_HALF) >> R_SUB) + 1;
    const int64_t f0 = (int64_t)first * R_ONE + R_HALF - ya; /* (0, 256] */
    ed->x = (int64_t)(xa - R_HALF) * ((int64_t)1 << 40) + ((f0 * ed->dx) >> R_SUB) + (F48 - 1) +
            (int64_t)(row - first) * ed->dx;
}

/* Edge from (xa, ya) to (xb, yb), ya < yb (Q8), positioned at pixel row
 * `row`, whose centre lies in (ya, yb]. Slope and start are rounded down. */
R_SIZE_INLINE void edge_init(r_edge *ed, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int32_t row)
{
    int64_t dx = xb - xa, dy = yb - ya, f = (int64_t)row * R_ONE + R_HALF - ya;
    uint64_t adx = (uint64_t)(dx < 0 ? -dx : dx), udy = (uint64_t)dy;
#if MBC_DIV64_USE_SOFT
    /* an edge under 256 rows with |slope| < 64 pixels a row, the common
     * case, in 32-bit words on a 32-bit core (the values of the 64-bit
     * code below; M4 -28 K instructions a frame): the slope floor(dx 2^48 /
     * dy) by long division in 16-bit digits, four 32-bit divisions (adx <
     * 2^22 itself, then three zero digits), and at its first row the start
     * x(ya) + floor(f slope / 256) from a 32x32->64 product by f <= 256 */
    const uint32_t adx32 = (uint32_t)adx, udy32 = (uint32_t)udy, f32 = (uint32_t)f;
    if (udy32 < 65536u && adx32 < (udy32 << 6)) {
        const uint32_t q1 = adx32 / udy32;
        uint32_t r = adx32 - q1 * udy32, q2, q3, q4, ph;
        uint64_t sl, p;
        q2 = (r << 16) / udy32;
        r = (r << 16) - q2 * udy32;
        q3 = (r << 16) / udy32;
        r = (r << 16) - q3 * udy32;
        q4 = (r << 16) / udy32;
        r = (r << 16) - q4 * udy32;
        sl = ((uint64_t)((q1 << 16) | q2) << 32) | ((q3 << 16) | q4);
        if (xb < xa)
            sl = 0u - sl - (r != 0);
        ed->dx = (int64_t)sl;
        if (f32 > (uint32_t)R_ONE) {
            edge_later_row(ed, xa, ya, row);
            return;
        }
        p = (uint64_t)(uint32_t)sl * f32;
        ph = (uint32_t)(p >> 32) + (uint32_t)(sl >> 32) * f32;
        ed->x = (int64_t)(((uint64_t)((uint32_t)((int32_t)ph >> R_SUB) + ((uint32_t)(xa - R_HALF) << 8)) << 32) |
                          (((uint32_t)p >> R_SUB) | (ph << (32 - R_SUB)))) + (F48 - 1);
        return;
    }
#endif

    if (adx < (udy << 6)) {
        /* |slope| < 64 pixels a row: floor(dx 2^48 / dy) */
        uint64_t sl;
        int inexact;
#if !MBC_DIV64_USE_SOFT
        if (adx < 32768u) {
            /* a native 64-bit divider: adx 2^48 fits 63 bits */
            sl = (adx << 48) / udy;
            inexact = sl * udy != adx << 48;
        } else
#endif
        {
            /* in two steps of 24 bits */
            uint64_t s1 = mbc_udiv64_32(adx << 24, (uint32_t)udy), r1 = (adx << 24) - s1 * udy;
            uint64_t s2 = mbc_udiv64_32(r1 << 24, (uint32_t)udy), r2 = (r1 << 24) - s2 * udy;
            sl = (s1 << 24) + s2;
            inexact = r2 != 0;
        }
        ed->dx = dx < 0 ? -(int64_t)sl - inexact : (int64_t)sl;
        if (f <= R_ONE) {
            /* first row of the edge: x(ya) + floor(f slope / 256), |f slope| < 2^62 */
            ed->x = (int64_t)(xa - R_HALF) * ((int64_t)1 << 40) + ((f * ed->dx) >> R_SUB) +
                    (F48 - 1);
        } else {
            edge_later_row(ed, xa, ya, row);
        }
        return;
    } else {
        /* the edge spans less than 2^13 / 64 pixels vertically */
        int64_t q = floordiv64(dx, dy);
        if (q >= (1 << 14) || q < -(1 << 14)) {
            ed->dx = 0; /* < 1/2 pixel tall: one row at most, never stepped within it */
        } else {
            uint64_t rem = (uint64_t)(dx - q * dy);
            uint64_t s1 = mbc_udiv64_32(rem << 24, (uint32_t)udy), r1 = (rem << 24) - s1 * udy;
            ed->dx = q * F48 + (int64_t)((s1 << 24) + mbc_udiv64_32(r1 << 24, (uint32_t)udy));
        }
    }
    {
        /* any row: x_edge(Y) - 0.5 = (xa - 128) / 256 + f dx / (256 dy) pixels */
        int64_t n = f * dx, d = dy * R_ONE; /* |n| < 2^44, d < 2^30 */
        int64_t qn = floordiv64(n, d), rem = n - qn * d;
        int64_t h = (int64_t)mbc_udiv64_32((uint64_t)rem << 24, (uint32_t)d);
        ed->x = (int64_t)(xa - R_HALF) * ((int64_t)1 << 40) + qn * F48 + h * ((int64_t)1 << 24) +
                (int64_t)mbc_udiv64_32((uint64_t)((rem << 24) - h * d) << 24, (uint32_t)d) + (F48 - 1);
    }
}

/* n 2^24 / a (per pixel with 16 extra bits, from Q8 numerators), a > 0,
 * saturated to +-GMAX. */
static inline int64_t grad(int64_t n, int64_t a)
{
    int64_t q, rem;

    if (n > -((int64_t)1 << 39) && n < ((int64_t)1 << 39)) {
        q = mbc_sdiv64(n * ((int64_t)1 << 24), a);
        return q > GMAX ? GMAX : q < -GMAX ? -GMAX : q;
    }
    q = n / a;
    rem = n % a;
    if (q >= ((int64_t)1 << 28) || q <= -((int64_t)1 << 28))
        return q > 0 ? GMAX : -GMAX;
    while (a >= ((int64_t)1 << 39)) {
        a >>= 1;
        rem /= 2;
    }
    q = q * ((int64_t)1 << 24) + rem * ((int64_t)1 << 24) / a;
    return q > GMAX ? GMAX : q < -GMAX ? -GMAX : q;
}

typedef struct r_geo {
    int32_t x0, y0, dx1, dy1, dx2, dy2;
    int32_t ox, oy;  /* reference pixel centre minus corner 0, Q8 (-256, 256) */
    int64_t area2;   /* > 0 (signs folded into the differences) */
    int big;         /* area2 >= 2^11: gradients from the reciprocal, no clamp */
    int32_t rcp;     /* 2^24 / area2 ~ rcp 2^-e (area_rcp) */
    int e;
} r_geo;

/* One reciprocal for all gradients of a triangle (one division instead of
 * eight; they cost 50-60 instructions each on a 32-bit core): area2 ~
 * m 2^(e - 32) with m its top 32 bits (top bit set), rcp = floor((2^63 - 1)
 * / m) / 2^8, 24 bits, so that 1 / area2 ~ rcp 2^-(23 + e) within a
 * relative 2^-23: far finer than the planes need (a 2^-23 slope error is
 * 0.002 texel over 16 pixels), and the same integers on every target. */
static inline void area_rcp(r_geo *g)
{
    const uint64_t a = (uint64_t)g->area2;
    const int e = 64 - mbc_clz64(a);
    const uint32_t m = e > 32 ? (uint32_t)(a >> (e - 32)) : (uint32_t)(a << (32 - e));
#if MBC_DIV64_USE_SOFT
    /* the same integer from two 16-bit digits instead of a 64/32 division:
     * floor((2^63 - 1) / m) / 2^8 = floor((2^63 - 1) / (2^8 m)), which is
     * floor(2^55 / m) except where 2^8 m divides 2^63, i.e. m = 2^31 */
    g->rcp = (int32_t)(mbc_divlu(1u << 23, 0, m) - (m == 0x80000000u));
#else
    g->rcp = (int32_t)(mbc_udiv64_32(((uint64_t)1 << 63) - 1u, m) >> 8);
#endif
    g->e = e - 1;
}

/* n 2^24 / area2 = n rcp / 2^(e - 1), rounded down, for |n| < 2^39 and
 * area2 >= 2^11 (|result| <= 2^52 (1 + 2^-23)); |n rcp| < 2^63: one
 * signed multiply and shift. */
R_ALWAYS_INLINE int64_t grad_rcp(const r_geo *g, int64_t n)
{
#if MBC_DIV64_USE_SOFT
    /* the same value from 32-bit words (11 <= e <= 62): the product from one
     * 32x32->64 and one 32x32 multiply (|n| < 2^39, so its high word is the
     * low word's carry plus n_hi rcp), the arithmetic shift in halves */
    const uint64_t p = (uint64_t)(uint32_t)n * (uint32_t)g->rcp;
    const uint32_t lo = (uint32_t)p;
    const int32_t hi = (int32_t)((uint32_t)(p >> 32) + (uint32_t)(int32_t)(n >> 32) * (uint32_t)g->rcp);
    const int e = g->e;
    if (e < 32)
        return (int64_t)(((uint64_t)(uint32_t)(hi >> e) << 32) | ((lo >> e) | ((uint32_t)hi << 1 << (31 - e))));
    return (int64_t)(hi >> (e - 32));
#else
    return (n * g->rcp) >> g->e;
#endif
}

/* Gradients of the plane through the attribute values of the sorted
 * corners, per pixel, e16. */
R_ALWAYS_INLINE void gradients(r_geo *g, int32_t a0, int32_t a1, int32_t a2, int64_t *gx,
                                 int64_t *gy)
{
    /* corner values lie in [0, 2^31): differences fit 32 bits, products of
     * them 64 (one multiply instruction on 32-bit cores) */
    int32_t d1 = a1 - a0, d2 = a2 - a0;
    int64_t nx = (int64_t)d1 * g->dy2 - (int64_t)d2 * g->dy1;
    int64_t ny = (int64_t)d2 * g->dx1 - (int64_t)d1 * g->dx2, x, y;

    /* |nx|, |ny| < 2^39: both biased sums below 2^40 */
    if (g->big && (((uint64_t)nx + ((uint64_t)1 << 39)) | ((uint64_t)ny + ((uint64_t)1 << 39))) <
                      ((uint64_t)1 << 40)) {
        /* area >= 2^11 (1/32 pixel^2): |n 2^24 / area| <= 2^52, no clamp */
        x = grad_rcp(g, nx);
        y = grad_rcp(g, ny);
    } else {
        x = grad(nx, g->area2);
        y = grad(ny, g->area2);
    }
    *gx = x;
    *gy = y;
}

/* The plane in 32 bits: gradients rounded to the attribute's own fraction
 * plus `keep` bits (U, V: Q28 corners kept at Q30; depth, light: 0), the
 * reference value from the e16 gradients. A sliver's gradient may exceed 32 bits: it
 * is kept modulo 2^32, as the plane is evaluated (r_z_at: exact there), but
 * the reference value's offsets are fractions of a pixel, so a wrapped
 * gradient cannot give it (it once did: tests/test_render_persp.c,
 * test_sliver_depth_wraps). */
R_ALWAYS_INLINE void plane32(r_geo *g, int32_t a0, int32_t a1, int32_t a2, uint32_t *c,
                             int32_t *gx, int32_t *gy, int keep)
{
    const int sh = 16 - keep;
    int64_t x, y;
    gradients(g, a0, a1, a2, &x, &y);
    *gx = (int32_t)(uint32_t)((x + ((int64_t)1 << (sh - 1))) >> sh);
    *gy = (int32_t)(uint32_t)((y + ((int64_t)1 << (sh - 1))) >> sh);
    *c = ((uint32_t)a0 << keep) + (uint32_t)((x * g->ox + y * g->oy) >> (R_SUB + sh));
}

/* The corners of kept triangle `ref`: its mesh-local indices t (the vertex
 * slots are vbase + t[k]); *mesh is its mesh, NULL for a clip pool triangle
 * (slots t[k] themselves, vbase 0). */
R_ALWAYS_INLINE const uint16_t *tri_slots(const mbc_render *r, uint32_t ref, const r_mesh **mesh,
                                          uint32_t *vbase)
{
    const r_mesh *m;
    if (ref >= R_REF_POOL) {
        *mesh = NULL;
        *vbase = 0;
        return r->ptri[ref - R_REF_POOL];
    }
    m = &r->mesh[r->nmesh - 1];
    while (m->tbase > ref)
        m--;
    *mesh = m;
    *vbase = m->vbase;
    return m->tris + 3u * (ref - m->tbase);
}

/* Texture coordinates of the corners (textured frames): u with the seam
 * (+1 width) and pole (mean of the others) corrections, and v. */
R_ALWAYS_INLINE void tri_uv(const mbc_render *r, uint32_t ref, const r_mesh *m, const uint16_t t[3],
                            int32_t u[3], int32_t v[3])
{
    int k;
    if (!m) {
        for (k = 0; k < 3; k++) {
            const uint16_t *uv = r->puv[t[k] - r->max_vertices];
            u[k] = (int32_t)uv[0] + ((r->vclip[t[k]] & R_U_HI) ? 65536 : 0);
            v[k] = uv[1];
        }
    } else {
        r_corner_uv(m->uv, t, m->tri_flags ? m->tri_flags[ref - m->tbase] : 0u, u, v);
    }
}

int r_kept_corners(const mbc_render *r, uint32_t k, int idx[3], int32_t u[3], int32_t v[3])
{
    const r_mesh *m;
    const uint16_t *t;
    uint32_t vbase, j;
    if (k >= r->ntri)
        return 0;
    t = tri_slots(r, r->ref[k], &m, &vbase);
    for (j = 0; j < 3; j++)
        idx[j] = (int)(vbase + t[j]);
    if (r->textured)
        tri_uv(r, r->ref[k], m, t, u, v);
    return 1;
}

int r_raster_triangle(const mbc_render *r, uint32_t ref, const r_band *band, const r_cont *in,
                      r_cont *out)
{
    const r_vert *vt = r->vert;
    int i0, i1, i2, k0 = 0, k1 = 1, k2 = 2, tmp;
    int32_t tu[3], tv[3];
    const r_mesh *mesh;
    const uint16_t *t;
    uint32_t vbase;
    const r_vert *s0, *s1, *s2;
    int32_t top, midl, bot, ra, rb;
    r_tctx c;
    r_geo g;
    r_edge el, es;
    int keep, mid_left, lower, setup = 0;
    int32_t y0, y1, y2, ty;

    if (in && in->ref == ref) {
        /* it continues from the band above: its planes and edges as they were
         * there, the edges one row on (the values whole-frame mode steps to) */
        R_COPY_PLANES(&c.p, &in->p);
        el = in->el;
        es = in->es;
        midl = in->midl;
        bot = in->bot;
        mid_left = in->mid_left;
        lower = in->lower;
        i1 = in->i1;
        i2 = in->i2;
        ra = band->y0;
        rb = bot < band->y1 - 1 ? bot : band->y1 - 1;
        keep = bot >= band->y1;
        el.x += el.dx;
        if (ra <= midl || lower)
            es.x += es.dx;
        goto rows;
    }
    t = tri_slots(r, ref, &mesh, &vbase);
    i0 = (int)(vbase + t[0]);
    i1 = (int)(vbase + t[1]);
    i2 = (int)(vbase + t[2]);
    y0 = vt[i0].y_q8;
    y1 = vt[i1].y_q8;
    y2 = vt[i2].y_q8;

    /* sort the corners by y (k* keep their submission positions) */
    if (y0 > y1) { tmp = i0; i0 = i1; i1 = tmp; tmp = k0; k0 = k1; k1 = tmp; ty = y0; y0 = y1; y1 = ty; }
    if (y1 > y2) { tmp = i1; i1 = i2; i2 = tmp; tmp = k1; k1 = k2; k2 = tmp; ty = y1; y1 = y2; y2 = ty; }
    if (y0 > y1) { tmp = i0; i0 = i1; i1 = tmp; tmp = k0; k0 = k1; k1 = tmp; ty = y0; y0 = y1; y1 = ty; }
    top = ((y0 - R_HALF) >> R_SUB) + 1;
    midl = (y1 - R_HALF) >> R_SUB;             /* last row of the upper part */
    bot = (y2 - R_HALF) >> R_SUB;
    keep = bot >= band->y1;
    if (top >= band->y1 || bot < band->y0)
        goto none;                             /* no row in this band */
    s0 = &vt[i0];
    s1 = &vt[i1];
    s2 = &vt[i2];
    ra = top > band->y0 ? top : band->y0;
    rb = bot < band->y1 - 1 ? bot : band->y1 - 1;
    if (ra > rb)
        goto none;
    g.x0 = s0->x_q8;
    g.y0 = s0->y_q8;
    c.p.c0 = g.x0 >> R_SUB;
    c.p.r0 = g.y0 >> R_SUB;
    g.ox = c.p.c0 * R_ONE + R_HALF - g.x0;
    g.oy = c.p.r0 * R_ONE + R_HALF - g.y0;
    g.dx1 = s1->x_q8 - g.x0;
    g.dy1 = s1->y_q8 - g.y0;
    g.dx2 = s2->x_q8 - g.x0;
    g.dy2 = s2->y_q8 - g.y0;
    g.area2 = (int64_t)g.dx1 * g.dy2 - (int64_t)g.dx2 * g.dy1;
    if (g.area2 == 0)
        goto none;
    mid_left = g.area2 < 0; /* middle corner left of the long edge */
    if (mid_left) {
        /* keep the divisor positive: negate the differences instead */
        g.area2 = -g.area2;
        g.dx1 = -g.dx1;
        g.dy1 = -g.dy1;
        g.dx2 = -g.dx2;
        g.dy2 = -g.dy2;
    }
    setup = R_SET_UP;
    g.big = g.area2 >= (1 << 11);
    if (g.big)
        area_rcp(&g);

    /* depth: z_S * 65535 in Q15 at the corners, linear in screen space */
    plane32(&g, (int32_t)(((int64_t)(R_W_ONE - s0->w_q30) * r->zk) >> 31),
          (int32_t)(((int64_t)(R_W_ONE - s1->w_q30) * r->zk) >> 31),
          (int32_t)(((int64_t)(R_W_ONE - s2->w_q30) * r->zk) >> 31), &c.p.z_q15, &c.p.dz_q15,
          &c.p.zy_q15, 0);
    if (r->textured) {
        tri_uv(r, ref, mesh, t, tu, tv);
        plane32(&g, (int32_t)(((int64_t)tu[k0] * s0->w_q30) >> 18),
              (int32_t)(((int64_t)tu[k1] * s1->w_q30) >> 18),
              (int32_t)(((int64_t)tu[k2] * s2->w_q30) >> 18), &c.p.u_q30, &c.p.ux_q30, &c.p.uy_q30, 2);
        plane32(&g, (int32_t)(((int64_t)tv[k0] * s0->w_q30) >> 18),
              (int32_t)(((int64_t)tv[k1] * s1->w_q30) >> 18),
              (int32_t)(((int64_t)tv[k2] * s2->w_q30) >> 18), &c.p.v_q30, &c.p.vx_q30, &c.p.vy_q30, 2);
    }
    if (r->lit) {
        uint32_t l0;
        plane32(&g, (int32_t)r->vlight[i0] << 16, (int32_t)r->vlight[i1] << 16,
                (int32_t)r->vlight[i2] << 16, &l0, &c.p.dl_q16, &c.p.ly_q16, 0);
        c.p.l_q16 = (int32_t)l0;
    } else {
        c.p.l_q16 = 255 << 16;
        c.p.ly_q16 = 0;
        c.p.dl_q16 = 0;
    }
    /* the long edge v0-v2 and the short edges v0-v1 (upper part), v1-v2 */
    edge_init(&el, s0->x_q8, s0->y_q8, s2->x_q8, s2->y_q8, ra);
    lower = 0;
    if (ra <= midl)
        edge_init(&es, s0->x_q8, s0->y_q8, s1->x_q8, s1->y_q8, ra);

rows:
    c.stride = band->stride;
    c.zrow = band->zb + (size_t)(ra - band->y0) * r->width;
    c.prow = band->pix + (size_t)(ra - band->y0) * band->stride;
    if (ra <= midl) {
        int32_t re = rb < midl ? rb : midl;
        r->rows(r, &c, mid_left ? &es : &el, mid_left ? &el : &es, ra, re);
        if (re == rb)
            goto done;
        el.x += el.dx;
        c.zrow += (size_t)(re + 1 - ra) * r->width;
        c.prow += (size_t)(re + 1 - ra) * band->stride;
        ra = re + 1;
    }
    if (!lower) {
        s1 = &vt[i1];
        s2 = &vt[i2];
        edge_init(&es, s1->x_q8, s1->y_q8, s2->x_q8, s2->y_q8, ra);
        lower = 1;
    }
    r->rows(r, &c, mid_left ? &es : &el, mid_left ? &el : &es, ra, rb);
done:
    if (keep && out) {
        /* (out may be in: everything of it has been read) */
        R_COPY_PLANES(&out->p, &c.p);
        out->el = el;
        out->es = es;
        out->midl = midl;
        out->bot = bot;
        out->mid_left = (uint8_t)mid_left;
        out->lower = (uint8_t)lower;
        out->i1 = (uint16_t)i1;
        out->i2 = (uint16_t)i2;
        out->ref = (uint16_t)ref;
    }
    return keep | setup;
none:
    if (keep && out)
        out->ref = R_NO_REF;                   /* a full set-up next band */
    return keep;
}
