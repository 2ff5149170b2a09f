/* Textured rows, spans and pixels (docs/rendering.md), one specialised copy
 * per mode.
 *
 * Perspective, per pixel. Along a span U = u w and V = v w (w = D / z_E)
 * are linear in x, and so is the depth, from which w follows (w = 1 -
 * z zc). A span evaluates the planes at its first pixel and steps U, V (Q30
 * of the texture size times w, signed: a rounding below 0 stays below 0)
 * and the depth by their gradients; a pixel that passes the depth test
 * (early reject, before any texel is read) takes one reciprocal of its w
 * (r_rcp_q23: 16 bits, one 32/32 division) and gets u = U / w, v = V / w
 * from the high words of two 32x32 products: Q21 of the texture size,
 * within a relative 2^-15 of the exact quotient of the stepped planes
 * (tests/test_render_persp.c measures it against a double-precision
 * reference: 0.0094 texel measured, 1/64 at most at 256 texels). s repeats by masking,
 * t is clamped per pixel, so no texture coordinate, however degenerate the
 * triangle, addresses outside the texture. */
#include "raster_pixels.h"

/* The codec's texture size (docs/bitstream.md, the session header's
 * default): row fillers of their own, with constant shifts and, for
 * nearest, masks (on x86-64 a variable shift ties up one register, cl; on
 * Thumb-2 those five values are registers the pixel loop is short of). */
#define STD_LW 8
#define STD_LH 7

/* A span [x0, x0 + n) of row `row`; std: the texture is STD_LW x STD_LH. */
/* What every span of a triangle's rows reads in its pixel loop, gathered
 * once a row-filler call (tex_rows): the loop holds more values than the
 * registers, and gcc keeps these in the caller's frame instead of copying
 * them from the contexts at every span (M4 -17 K instructions a frame,
 * x86-64 -6 K). */
typedef struct span_consts {
    const uint8_t *tex;
    uint32_t duw, dvw, zc;              /* U, V steps a pixel; the depth-to-w constant */
    int32_t dz, dl;                     /* depth and light steps a pixel */
} span_consts;

R_ALWAYS_INLINE void tex_span(const r_tconst *tk, const span_consts *sc, const r_tctx *t,
                              int32_t row, uint16_t *zb, uint8_t *p, int32_t x0, int32_t n,
                              int tf, int of, int bil, int lit, int depth, int std)
{
    const int32_t dx = x0 - t->p.c0, dy = row - t->p.r0;
    const int bpp = of == P565 ? 2 : 3;
    const uint8_t *tex = sc->tex;
    const unsigned lw = std ? STD_LW : tk->lw, shu = std ? 21 - STD_LW : tk->shu;
    const unsigned shv = std ? 21 - STD_LH : tk->shv;
    const unsigned bsu = std ? 33 - STD_LW : tk->bsh[0], bsv = std ? 33 - STD_LH : tk->bsh[1];
    const uint32_t wm = std && !bil ? (1u << STD_LW) - 1u : tk->wm;
    const uint32_t hm = std && !bil ? (1u << STD_LH) - 1u : (uint32_t)tk->hmax;
    const uint32_t duw = sc->duw, dvw = sc->dvw, zc = sc->zc;
    const int32_t dz = sc->dz, dl = sc->dl;
    /* the first pixel's depth clamped (a pixel a rounding below the near
     * plane is drawn at 0); U, V at Q30 (U < 2 and V < 1 inside the
     * triangle; stepped modulo 2^32, only a sliver's wrap) */
    uint32_t z = r_z_clamp(r_z_at(t, dx, dy));
    uint32_t uw = r_plane32_at(t->p.u_q30, t->p.ux_q30, t->p.uy_q30, dx, dy);
    uint32_t vw = r_plane32_at(t->p.v_q30, t->p.vx_q30, t->p.vy_q30, dx, dy);
    int32_t l = lit ? r_l_at(t, dx, dy) : 0, i;

    for (i = 0; i < n; i++) {
        const uint32_t zz = z >> 15;
        if (!depth || zz < zb[i]) {
            /* a pixel that passed the test has z < 65535 2^15: w in range */
            const uint32_t zw = depth ? z : r_z_clamp(z);
            const int32_t r = (int32_t)r_rcp_q23(R_W_ONE - (uint32_t)(((uint64_t)zw * zc) >> 33));
            /* Q30 x Q23 (r < 2^31: signed 32 x 32 products, one instruction
             * on Thumb-2) = Q53 of the size; its high word Q21 */
            const int64_t pu = (int64_t)(int32_t)uw * r;
            const int64_t pv = (int64_t)(int32_t)vw * r;
            if (depth)
                zb[i] = (uint16_t)zz;
            if (bil) {
                /* texels Q20 (R_TEXF); u modulo 2^32, i.e. modulo the width */
                const uint32_t u20 = (uint32_t)(pu >> bsu);
                const int32_t v20 = (int32_t)(pv >> bsv);
                if (of == P565 && !lit) {
                    ((uint16_t *)(void *)p)[i] = (uint16_t)bilinear(tex, tf, lw, wm, (int32_t)hm, u20, v20, 1);
                } else {
                    uint32_t c = bilinear(tex, tf, lw, wm, (int32_t)hm, u20, v20, 0);
                    if (lit)
                        c = modulate(c, l);
                    put888(p + bpp * i, of, c);
                }
            } else {
                /* texel row (clamped) and column: the high words (Q21) shifted */
                const int32_t jv = (int32_t)(pv >> 32) >> shv;
                uint32_t j = (uint32_t)jv;
                size_t k;
                if (j > hm)
                    j = jv < 0 ? 0u : hm;
                k = ((size_t)j << lw) + (((uint32_t)((uint64_t)pu >> 32) >> shu) & wm);
                if (!lit && tf == of) {
                    if (of == P565) {
                        ((uint16_t *)(void *)p)[i] = ((const uint16_t *)(const void *)tex)[k];
                    } else {
                        p[3 * i] = tex[3 * k];
                        p[3 * i + 1] = tex[3 * k + 1];
                        p[3 * i + 2] = tex[3 * k + 2];
                    }
                } else if (lit && tf == P565 && of == P565) {
                    ((uint16_t *)(void *)p)[i] = modulate565(((const uint16_t *)(const void *)tex)[k], l);
                } else {
                    uint32_t c = texel888(tex, tf, (uint32_t)k);
                    if (lit)
                        c = modulate(c, l);
                    put888(p + bpp * i, of, c);
                }
            }
        }
        z += (uint32_t)dz;
        uw += duw;
        vw += dvw;
        if (lit)
            l += dl;
    }
}

/* ---- Rows ------------------------------------------------------------------------ */

R_ALWAYS_INLINE void tex_rows(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re,
                              int32_t ra, int32_t rb, int tf, int of, int bil, int lit,
                              int depth, int std)
{
    const int32_t wmax = (int32_t)r->width - 1;
    const size_t zstride = r->width, pstride = t->stride;
    const unsigned bpp = of == P565 ? 2u : 3u;
    int64_t xl = le->x, xr = re->x;
    uint16_t *zrow = t->zrow;
    uint8_t *prow = t->prow;
    int32_t row;
    span_consts sc;
    sc.tex = (const uint8_t *)r->tex.texels;
    sc.duw = (uint32_t)t->p.ux_q30;
    sc.dvw = (uint32_t)t->p.vx_q30;
    sc.zc = r->zc;
    sc.dz = t->p.dz_q15;
    sc.dl = t->p.dl_q16;

    for (row = ra;; row++) {
        int32_t x0, x1;
        r_row_cols(xl, xr, wmax, &x0, &x1);
        if (x0 <= x1)
            tex_span(&r->tk, &sc, t, row, zrow + x0, prow + (size_t)x0 * bpp, x0, x1 - x0 + 1, tf, of, bil,
                     lit, depth, std);
        if (row == rb)
            break;
        xl += le->dx;
        xr += re->dx;
        zrow += zstride;
        prow += pstride;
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
        int32_t x0, x1;
        r_row_cols(le->x, re->x, wmax, &x0, &x1);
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

/* name for any texture, name##s for the codec's */
#define TEX_VARIANT(name, tf, of, bil, lit)                                                  \
    static void name(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, \
                     int32_t rb)                                                             \
    {                                                                                        \
        tex_rows(r, t, le, re, ra, rb, tf, of, bil, lit, 1, 0);                              \
    }                                                                                        \
    static void name##s(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re,        \
                        int32_t ra, int32_t rb)                                              \
    {                                                                                        \
        tex_rows(r, t, le, re, ra, rb, tf, of, bil, lit, 1, 1);                              \
    }
#if EN_T5 && EN_O5
#if EN_UL
TEX_VARIANT(t55n, P565, P565, 0, 0)
#define T55N t55n
#define T55NS t55ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t55b, P565, P565, 1, 0)
#define T55B t55b
#define T55BS t55bs
#endif
#if EN_LI
TEX_VARIANT(t55nl, P565, P565, 0, 1)
#define T55NL t55nl
#define T55NLS t55nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t55bl, P565, P565, 1, 1)
#define T55BL t55bl
#define T55BLS t55bls
#endif
#endif
#if EN_T5 && EN_O8
#if EN_UL
TEX_VARIANT(t58n, P565, P888, 0, 0)
#define T58N t58n
#define T58NS t58ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t58b, P565, P888, 1, 0)
#define T58B t58b
#define T58BS t58bs
#endif
#if EN_LI
TEX_VARIANT(t58nl, P565, P888, 0, 1)
#define T58NL t58nl
#define T58NLS t58nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t58bl, P565, P888, 1, 1)
#define T58BL t58bl
#define T58BLS t58bls
#endif
#endif
#if EN_T8 && EN_O5
#if EN_UL
TEX_VARIANT(t85n, P888, P565, 0, 0)
#define T85N t85n
#define T85NS t85ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t85b, P888, P565, 1, 0)
#define T85B t85b
#define T85BS t85bs
#endif
#if EN_LI
TEX_VARIANT(t85nl, P888, P565, 0, 1)
#define T85NL t85nl
#define T85NLS t85nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t85bl, P888, P565, 1, 1)
#define T85BL t85bl
#define T85BLS t85bls
#endif
#endif
#if EN_T8 && EN_O8
#if EN_UL
TEX_VARIANT(t88n, P888, P888, 0, 0)
#define T88N t88n
#define T88NS t88ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t88b, P888, P888, 1, 0)
#define T88B t88b
#define T88BS t88bs
#endif
#if EN_LI
TEX_VARIANT(t88nl, P888, P888, 0, 1)
#define T88NL t88nl
#define T88NLS t88nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t88bl, P888, P888, 1, 1)
#define T88BL t88bl
#define T88BLS t88bls
#endif
#endif
#ifndef T55N
#define T55N NULL
#define T55NS NULL
#endif
#ifndef T55B
#define T55B NULL
#define T55BS NULL
#endif
#ifndef T55NL
#define T55NL NULL
#define T55NLS NULL
#endif
#ifndef T55BL
#define T55BL NULL
#define T55BLS NULL
#endif
#ifndef T58N
#define T58N NULL
#define T58NS NULL
#endif
#ifndef T58B
#define T58B NULL
#define T58BS NULL
#endif
#ifndef T58NL
#define T58NL NULL
#define T58NLS NULL
#endif
#ifndef T58BL
#define T58BL NULL
#define T58BLS NULL
#endif
#ifndef T85N
#define T85N NULL
#define T85NS NULL
#endif
#ifndef T85B
#define T85B NULL
#define T85BS NULL
#endif
#ifndef T85NL
#define T85NL NULL
#define T85NLS NULL
#endif
#ifndef T85BL
#define T85BL NULL
#define T85BLS NULL
#endif
#ifndef T88N
#define T88N NULL
#define T88NS NULL
#endif
#ifndef T88B
#define T88B NULL
#define T88BS NULL
#endif
#ifndef T88NL
#define T88NL NULL
#define T88NLS NULL
#endif
#ifndef T88BL
#define T88BL NULL
#define T88BLS NULL
#endif

#if EN_TM
/* Without depth test (MBC_RENDER_NO_DEPTH, a test/overlay mode): one copy
 * with the formats, filter and lighting decided at run time. */
static void tex_nodepth(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra,
                        int32_t rb)
{
    tex_rows(r, t, le, re, ra, rb, r->tex.format, r->format,
             (r->params.flags & MBC_RENDER_BILINEAR) != 0, r->lit, 0, 0);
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

/* [codec texture size][texture format][output format][bilinear][lit] */
static const r_rows_fn tex_rows_fn[2][2][2][2][2] = {
    {{{{T55N, T55NL}, {T55B, T55BL}}, {{T58N, T58NL}, {T58B, T58BL}}},
     {{{T85N, T85NL}, {T85B, T85BL}}, {{T88N, T88NL}, {T88B, T88BL}}}},
    {{{{T55NS, T55NLS}, {T55BS, T55BLS}}, {{T58NS, T58NLS}, {T58BS, T58BLS}}},
     {{{T85NS, T85NLS}, {T85BS, T85BLS}}, {{T88NS, T88NLS}, {T88BS, T88BLS}}}},
};

void r_pick_rows(mbc_render *r, int std_ok)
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
        r->rows = tex_rows_fn[std_ok && r->tex.log2_width == STD_LW && r->tex.log2_height == STD_LH]
                             [r->tex.format][r->format][(f & MBC_RENDER_BILINEAR) ? 1 : 0]
                             [r->lit ? 1 : 0];
}
