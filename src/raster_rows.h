/* The textured row filler's body (docs/rendering.md), one specialised copy
 * per mode: raster_span.c instantiates it for any texture size,
 * raster_span_std.c for the codec's 256 x 128 (constant shifts and masks),
 * each file defining TEX_VARIANT(name, texture format, output format,
 * bilinear, lit) before including this. Two files so that a build for size
 * can make the codec's copies fast and the others small (the firmware:
 * ports/cortex-m/cortex-m.mk, FW_OPT_raster_span_std).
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
#ifndef MBC_RASTER_ROWS_H
#define MBC_RASTER_ROWS_H

#include "raster_pixels.h"

/* The codec's texture size (docs/bitstream.md, the session header's
 * default): row fillers of their own, with constant shifts and, for
 * nearest, masks (on x86-64 a variable shift ties up one register, cl; on
 * Thumb-2 those five values are registers the pixel loop is short of). */
#define STD_LW 8
#define STD_LH 7

/* The row filler r_<name>s for the codec's texture (raster_span_std.c),
 * declared here once for both files. */
#define R_ROWS_STD(name)                                                                        \
    void r_##name##s(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, \
                     int32_t rb)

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


#endif

/* The variants (and the names the row table of raster_span.c uses): */
#ifndef TEX_VARIANT
#error "define TEX_VARIANT before including raster_rows.h"
#endif
#if EN_T5 && EN_O5
#if EN_UL
TEX_VARIANT(t55n, P565, P565, 0, 0)
#define T55N t55n
#define T55NS r_t55ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t55b, P565, P565, 1, 0)
#define T55B t55b
#define T55BS r_t55bs
#endif
#if EN_LI
TEX_VARIANT(t55nl, P565, P565, 0, 1)
#define T55NL t55nl
#define T55NLS r_t55nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t55bl, P565, P565, 1, 1)
#define T55BL t55bl
#define T55BLS r_t55bls
#endif
#endif
#if EN_T5 && EN_O8
#if EN_UL
TEX_VARIANT(t58n, P565, P888, 0, 0)
#define T58N t58n
#define T58NS r_t58ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t58b, P565, P888, 1, 0)
#define T58B t58b
#define T58BS r_t58bs
#endif
#if EN_LI
TEX_VARIANT(t58nl, P565, P888, 0, 1)
#define T58NL t58nl
#define T58NLS r_t58nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t58bl, P565, P888, 1, 1)
#define T58BL t58bl
#define T58BLS r_t58bls
#endif
#endif
#if EN_T8 && EN_O5
#if EN_UL
TEX_VARIANT(t85n, P888, P565, 0, 0)
#define T85N t85n
#define T85NS r_t85ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t85b, P888, P565, 1, 0)
#define T85B t85b
#define T85BS r_t85bs
#endif
#if EN_LI
TEX_VARIANT(t85nl, P888, P565, 0, 1)
#define T85NL t85nl
#define T85NLS r_t85nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t85bl, P888, P565, 1, 1)
#define T85BL t85bl
#define T85BLS r_t85bls
#endif
#endif
#if EN_T8 && EN_O8
#if EN_UL
TEX_VARIANT(t88n, P888, P888, 0, 0)
#define T88N t88n
#define T88NS r_t88ns
#endif
#if EN_BI && EN_UL
TEX_VARIANT(t88b, P888, P888, 1, 0)
#define T88B t88b
#define T88BS r_t88bs
#endif
#if EN_LI
TEX_VARIANT(t88nl, P888, P888, 0, 1)
#define T88NL t88nl
#define T88NLS r_t88nls
#endif
#if EN_BI && EN_LI
TEX_VARIANT(t88bl, P888, P888, 1, 1)
#define T88BL t88bl
#define T88BLS r_t88bls
#endif
#endif
