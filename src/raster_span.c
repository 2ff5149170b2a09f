/* Rows, spans and pixel loops (docs/rendering.md).
 *
 * Perspective. Along a span U = u w and V = v w (w = D / z_E) are linear in
 * x, so u = U / w is exact wherever one reciprocal is spent. A span is cut
 * into segments; at the first pixel of each ("knot") one reciprocal 1/w
 * gives u, v exactly and their exact x-derivatives s = du/dx, and with
 * a = w_x / w the exact u along the segment is
 *   u(k) = u0 + s k / (1 + a k).
 * The loop steps its Taylor parabola u0 + s k - s a k^2 by forward
 * differences (two adds per coordinate and pixel, no division). The error is
 * s k (a k)^2 / (1 + a k). A segment ends after at most R_SEG pixels, before
 * |a k| exceeds 1/16, and before |s| k (a k)^2 exceeds 2^-8 texel (checked
 * once per triangle when it holds for all its spans, else per span), so
 * every texel coordinate is within 2^-8 texel of the exact perspective
 * value plus the forward differences' rounding (< 2^-12 texel).
 * tests/test_render_persp.c measures it against a double-precision
 * reference (worst 0.0027 texel).
 *
 * Depth z (Q15 of z16) is linear in screen space: one add per pixel, tested
 * before the texel is fetched (early reject). v: on the fast path the
 * triangle's corner range keeps it inside the texture (v lies between the
 * corner values, the approximation within a margin of them); the general
 * path clamps knots, checks each segment's last pixel (the parabola is
 * monotonic there) and masks rows. s repeats by masking. */
#include "raster_pixels.h"
/* The fast path's pixels: u and v stepped together in one 64-bit word
 * (u in the high half, v in the low), which is exact because v stays
 * inside [0, 2^32) at every pixel of the fast path (the triangle's bounds
 * keep it inside the texture): adding d = du 2^32 + dv (d += dd alike) gives
 * the same halves as stepping u (mod 2^32) and v apart. Fewer live
 * registers than pixels(); the same values. */
R_ALWAYS_INLINE void pixels_fast(const uint8_t *tex, unsigned lw, uint32_t wm, int32_t hmax,
                                 uint16_t *zb, uint8_t *p, int32_t n, uint32_t z, int32_t dz,
                                 uint64_t uv, uint64_t duv, uint64_t dduv, int32_t l,
                                 int32_t dl, int tf, int of, int bil, int lit)
{
    const int bpp = of == P565 ? 2 : 3;
    const size_t tw = (size_t)1 << lw;
    uint16_t *const end = zb + n;

    (void)hmax;
    for (; zb != end; zb++, p += bpp) {
        uint32_t zz = z >> 15;
        if (zz < *zb) {
            const uint32_t u = (uint32_t)(uv >> 32);
            const int32_t v = (int32_t)(uint32_t)uv;
            *zb = (uint16_t)zz;
            if (!bil && !lit && tf == of) {
                size_t t = (size_t)((uint32_t)v >> R_TEXF) * tw + ((u >> R_TEXF) & wm);
                if (of == P565) {
                    *(uint16_t *)(void *)p = ((const uint16_t *)(const void *)tex)[t];
                } else {
                    p[0] = tex[3 * t];
                    p[1] = tex[3 * t + 1];
                    p[2] = tex[3 * t + 2];
                }
            } else {
                uint32_t c;
                if (bil && !lit && of == P565) {
                    *(uint16_t *)(void *)p = (uint16_t)bilinear(tex, tf, lw, wm, hmax, u, v, 1);
                    goto next;
                }
                if (!bil && lit && tf == P565 && of == P565) {
                    *(uint16_t *)(void *)p = modulate565(
                        ((const uint16_t *)(const void *)tex)[(((uint32_t)v >> R_TEXF) << lw) | ((u >> R_TEXF) & wm)], l);
                    goto next;
                }
                if (bil)
                    c = bilinear(tex, tf, lw, wm, hmax, u, v, 0);
                else
                    c = texel888(tex, tf, (((uint32_t)v >> R_TEXF) << lw) | ((u >> R_TEXF) & wm));
                if (lit)
                    c = modulate(c, l);
                put888(p, of, c);
            }
        }
    next:
        z += (uint32_t)dz;
        uv += duv;
        duv += dduv;
        if (lit)
            l += dl;
    }
}

/* A span [x0, x0 + n) of row `row`: one segment when the triangle's bounds
 * allow it (the usual case), else the general path. */
R_ALWAYS_INLINE void tex_span(const mbc_render *r, const r_tctx *t, int32_t row, uint16_t *zb,
                              uint8_t *p, int32_t x0, int32_t n, int tf, int of, int bil,
                              int lit, int depth)
{
    const int64_t dx = x0 - t->c0, dy = row - t->r0;
    const uint32_t zs = r_z_at(t, (int32_t)dx, (int32_t)dy);
    int64_t ue = r_plane(t->u, t->ux, t->uy, dx, dy);
    int64_t ve = r_plane(t->v, t->vx, t->vy, dx, dy);
    int32_t l = lit ? r_l_at(t, (int32_t)dx, (int32_t)dy) : 0;
    int32_t du = 0, ddu = 0, dv = 0, ddv = 0;
    uint32_t z, w, rcp, u0;
    int32_t v0;

    if (n - 1 > t->mlim || !t->vsafe) {
        r_span_general(r, t, zb, p, n, zs, ue, ve, l);
        return;
    }
    /* the knot: exact u, v and their x-derivatives at the first pixel */
    z = r_z_clamp(zs);
    w = R_W_ONE - (uint32_t)(((uint64_t)z * t->zc) >> 33);
    rcp = r_rcp_q23(w);
    {
        /* knot factors of type r_kf: 32 bits on 32-bit cores */
        const uint32_t uq = r_shr_lo((int64_t)(r_kf)(ue >> 16) * rcp, t->shu);
        const uint32_t vq = r_shr_lo((int64_t)(r_kf)(ve >> 16) * rcp, t->shv);
        u0 = uq;
        v0 = (int32_t)vq;
        if (n > 1) {
            const r_kf a = (r_kf)(((int64_t)(r_kf)t->wx * rcp) >> 23); /* w_x / w, Q32 */
            const r_kf su = r_shr_kf((int64_t)(r_kf)t->ux_q28 * rcp, t->shu) -
                            (r_kf)(((int64_t)R_KF_U(uq) * a) >> 32);
            const r_kf sv = r_shr_kf((int64_t)(r_kf)t->vx_q28 * rcp, t->shv) -
                            (r_kf)(((int64_t)R_KF_U(vq) * a) >> 32);
            const r_kf sau = (r_kf)(((int64_t)su * a) >> 32);
            const r_kf sav = (r_kf)(((int64_t)sv * a) >> 32);
            if (n - 1 > t->mfast && !taylor_ok(su, sv, a, n - 1)) {
                r_span_general(r, t, zb, p, n, zs, ue, ve, l);
                return;
            }
            du = (int32_t)(su - sau);
            ddu = (int32_t)(-2 * sau);
            dv = (int32_t)(sv - sav);
            ddv = (int32_t)(-2 * sav);
        }
    }
    if (depth)
        pixels_fast(t->tex, t->lw, t->wm, t->hmax, zb, p, n, z, t->dz_q15,
                    ((uint64_t)u0 << 32) + (uint64_t)(uint32_t)v0,
                    ((uint64_t)(uint32_t)du << 32) + (uint64_t)(int64_t)dv,
                    ((uint64_t)(uint32_t)ddu << 32) + (uint64_t)(int64_t)ddv, l, t->dl_q16, tf,
                    of, bil, lit);
    else
        pixels(t->tex, t->lw, t->wm, t->hmax, zb, p, n, z, t->dz_q15, u0, du, ddu, v0, dv, ddv, l,
               t->dl_q16, tf, of, bil, lit, depth, 0);
}

/* ---- Rows ------------------------------------------------------------------------ */

R_ALWAYS_INLINE void tex_rows(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re,
                              int32_t ra, int32_t rb, int tf, int of, int bil, int lit,
                              int depth)
{
    const int32_t wmax = (int32_t)r->width - 1;
    const unsigned bpp = of == P565 ? 2u : 3u;
    int64_t xl = le->x, xr = re->x;
    uint16_t *zrow = t->zrow;
    uint8_t *prow = t->prow;
    int32_t row;

    for (row = ra;; row++) {
        int32_t x0 = (int32_t)(xl >> 48), x1 = (int32_t)(xr >> 48) - 1;
        if (x0 < 0)
            x0 = 0;
        if (x1 > wmax)
            x1 = wmax;
        if (x0 <= x1)
            tex_span(r, t, row, zrow + x0, prow + (size_t)x0 * bpp, x0, x1 - x0 + 1, tf, of,
                     bil, lit, depth);
        if (row == rb)
            break;
        xl += le->dx;
        xr += re->dx;
        zrow += r->width;
        prow += t->stride;
    }
    le->x = xl;
    re->x = xr;
}

#if !defined(MBC_RENDER_NO_TEST_MODES)
/* Test mode: every write adds one to the pixel. */
static void count_rows(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra,
                       int32_t rb)
{
    const int32_t wmax = (int32_t)r->width - 1;
    uint8_t *prow = t->prow;
    int32_t row, i;

    for (row = ra;; row++) {
        int32_t x0 = (int32_t)(le->x >> 48), x1 = (int32_t)(re->x >> 48) - 1;
        if (x0 < 0)
            x0 = 0;
        if (x1 > wmax)
            x1 = wmax;
        for (i = x0; i <= x1; i++) {
            if (r->format == P565)
                ((uint16_t *)(void *)prow)[i]++;
            else
                prow[3 * i]++;
        }
        if (row == rb)
            return;
        le->x += le->dx;
        re->x += re->dx;
        prow += t->stride;
    }
}

#endif

#define TEX_VARIANT(name, tf, of, bil, lit)                                                  \
    static void name(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, \
                     int32_t rb)                                                             \
    {                                                                                        \
        tex_rows(r, t, le, re, ra, rb, tf, of, bil, lit, 1);                                 \
    }
#if EN_T5 && EN_O5
#if EN_UL
TEX_VARIANT(t55n, P565, P565, 0, 0)
#define T55N t55n
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t55b, P565, P565, 1, 0)
#define T55B t55b
#endif
#if EN_LI
TEX_VARIANT(t55nl, P565, P565, 0, 1)
#define T55NL t55nl
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t55bl, P565, P565, 1, 1)
#define T55BL t55bl
#endif
#endif
#if EN_T5 && EN_O8
#if EN_UL
TEX_VARIANT(t58n, P565, P888, 0, 0)
#define T58N t58n
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t58b, P565, P888, 1, 0)
#define T58B t58b
#endif
#if EN_LI
TEX_VARIANT(t58nl, P565, P888, 0, 1)
#define T58NL t58nl
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t58bl, P565, P888, 1, 1)
#define T58BL t58bl
#endif
#endif
#if EN_T8 && EN_O5
#if EN_UL
TEX_VARIANT(t85n, P888, P565, 0, 0)
#define T85N t85n
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t85b, P888, P565, 1, 0)
#define T85B t85b
#endif
#if EN_LI
TEX_VARIANT(t85nl, P888, P565, 0, 1)
#define T85NL t85nl
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t85bl, P888, P565, 1, 1)
#define T85BL t85bl
#endif
#endif
#if EN_T8 && EN_O8
#if EN_UL
TEX_VARIANT(t88n, P888, P888, 0, 0)
#define T88N t88n
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t88b, P888, P888, 1, 0)
#define T88B t88b
#endif
#if EN_LI
TEX_VARIANT(t88nl, P888, P888, 0, 1)
#define T88NL t88nl
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t88bl, P888, P888, 1, 1)
#define T88BL t88bl
#endif
#endif
#ifndef T55N
#define T55N NULL
#endif
#ifndef T55B
#define T55B NULL
#endif
#ifndef T55NL
#define T55NL NULL
#endif
#ifndef T55BL
#define T55BL NULL
#endif
#ifndef T58N
#define T58N NULL
#endif
#ifndef T58B
#define T58B NULL
#endif
#ifndef T58NL
#define T58NL NULL
#endif
#ifndef T58BL
#define T58BL NULL
#endif
#ifndef T85N
#define T85N NULL
#endif
#ifndef T85B
#define T85B NULL
#endif
#ifndef T85NL
#define T85NL NULL
#endif
#ifndef T85BL
#define T85BL NULL
#endif
#ifndef T88N
#define T88N NULL
#endif
#ifndef T88B
#define T88B NULL
#endif
#ifndef T88NL
#define T88NL NULL
#endif
#ifndef T88BL
#define T88BL NULL
#endif

#if EN_TM
/* Without depth test (MBC_RENDER_NO_DEPTH, a test/overlay mode): one copy
 * with the formats, filter and lighting decided at run time. */
static void tex_nodepth(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra,
                        int32_t rb)
{
    tex_rows(r, t, le, re, ra, rb, r->tex.format, r->format,
             (r->params.flags & MBC_RENDER_BILINEAR) != 0, r->lit, 0);
}
#endif
#if !EN_TM
#define count_rows ((r_rows_fn)0)
#define tex_nodepth ((r_rows_fn)0)
#endif
#if EN_O5
#define flat5 r_flat5
#else
#define flat5 ((r_rows_fn)0)
#endif
#if EN_O8
#define flat8 r_flat8
#else
#define flat8 ((r_rows_fn)0)
#endif
#if EN_TM
#define flat5nd r_flat5nd
#define flat8nd r_flat8nd
#else
#define flat5nd ((r_rows_fn)0)
#define flat8nd ((r_rows_fn)0)
#endif

/* [texture format][output format][bilinear][lit] */
static const r_rows_fn tex_rows_fn[2][2][2][2] = {
    {{{T55N, T55NL}, {T55B, T55BL}}, {{T58N, T58NL}, {T58B, T58BL}}},
    {{{T85N, T85NL}, {T85B, T85BL}}, {{T88N, T88NL}, {T88B, T88BL}}},
};

void r_pick_rows(mbc_render *r)
{
    uint32_t f = r->params.flags;

    if (f & MBC_RENDER_COUNT)
        r->rows = count_rows;
    else if (!r->textured)
        r->rows = (f & MBC_RENDER_NO_DEPTH) ? (r->format == P565 ? flat5nd : flat8nd)
                                            : (r->format == P565 ? flat5 : flat8);
    else if (f & MBC_RENDER_NO_DEPTH)
        r->rows = tex_nodepth;
    else
        r->rows = tex_rows_fn[r->tex.format][r->format][(f & MBC_RENDER_BILINEAR) ? 1 : 0]
                             [r->lit ? 1 : 0];
}
