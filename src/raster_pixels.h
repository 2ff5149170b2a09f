/* Texels, pixel loops and span knots shared by the rasteriser's fast rows
 * (raster_span.c, built for speed) and its rare paths (raster_general.c,
 * built for size): raster_span.c describes the perspective method. */
#ifndef MBC_RASTER_PIXELS_H
#define MBC_RASTER_PIXELS_H

#include "render_internal.h"

/* x clamped to 0..255: one USAT where the core has it (ARMv7E-M, v6+) */
#if defined(__ARM_FEATURE_SAT) && defined(__GNUC__)
#define r_clamp255(x) ((uint32_t)__builtin_arm_usat((x), 8))
#else
R_ALWAYS_INLINE uint32_t r_clamp255(int32_t x) { return (uint32_t)(x < 0 ? 0 : x > 255 ? 255 : x); }
#endif

#define P565 MBC_PIX_RGB565
#define P888 MBC_PIX_RGB888
#define VMARGIN 32 /* Q20 LSB: knots of v stay this far inside the texture */

typedef char r_seg_check_[(R_SEG >= 1 && R_SEG <= 16) ? 1 : -1];

/* Specialised row fillers, one per mode; the build switches that drop
 * modes (EN_*) are in render_internal.h. */

/* ---- Texels ------------------------------------------------------------------ */

/* Texel i as 0x00RRGGBB. */
R_ALWAYS_INLINE uint32_t texel888(const uint8_t *tex, int tf, uint32_t i)
{
    if (tf == P565)
        return r_565_to_888(((const uint16_t *)(const void *)tex)[i]);
    tex += 3 * i;
    return ((uint32_t)tex[0] << 16) | ((uint32_t)tex[1] << 8) | tex[2];
}

/* Bilinear filter at texel coordinates (u, v) Q20, texel centres at +0.5,
 * s repeat, t clamp to edge. 8-bit weights as llvmpipe: the weight of the
 * upper row is floor(256 beta), beta measured in OpenGL's t direction (up);
 * the four products w_ij (sum 65536) weight the texels, one rounding at the
 * end. RGB565 texels are blended in a 64-bit "spread" word (B bits 0..20,
 * G 21..42, R 43..63: 31 * 65536 < 2^21, 63 * 65536 < 2^22), RGB888 texels
 * as R|B in 64 bits and G alone. Returns 0x00RRGGBB, or with out565 the
 * RGB565 value (5/6-bit blend, rounded). */
/* (r << 32 | g << 16 | b) of a 16-bit texel: c copied to bits 0, 16 and 32
 * by one multiply (no carries: c < 2^16), then masked */
#define SPREAD565(c) (((uint64_t)(c) * UINT64_C(0x100010001)) & UINT64_C(0x0000F80007E0001F))
R_ALWAYS_INLINE uint32_t bilinear(const uint8_t *tex, int tf, unsigned lw, uint32_t wm,
                                  int32_t hmax, uint32_t u, int32_t v, int out565)
{
    uint32_t uu = u - (1u << (R_TEXF - 1));
    int32_t vv = v - (1 << (R_TEXF - 1));
    uint32_t i0 = (uu >> R_TEXF) & wm, i1 = (i0 + 1u) & wm;
    int32_t j = vv >> R_TEXF;
    uint32_t j0 = j < 0 ? 0u : j > hmax ? (uint32_t)hmax : (uint32_t)j;
    uint32_t j1 = j + 1 < 0 ? 0u : j + 1 > hmax ? (uint32_t)hmax : (uint32_t)(j + 1);
    uint32_t wx = (uu >> (R_TEXF - 8)) & 255u;
    uint32_t wy = ((1u << R_TEXF) - ((uint32_t)vv & ((1u << R_TEXF) - 1u))) >> (R_TEXF - 8);
    uint32_t w00 = (256u - wx) * wy, w10 = wx * wy;
    uint32_t w01 = (256u - wx) * (256u - wy), w11 = wx * (256u - wy);
    size_t r0 = (size_t)j0 << lw, r1 = (size_t)j1 << lw;

    if (tf == P565) {
        const uint16_t *t = (const uint16_t *)(const void *)tex;
        uint64_t acc = SPREAD565(t[r0 + i0]) * w00 + SPREAD565(t[r0 + i1]) * w10 +
                       SPREAD565(t[r1 + i0]) * w01 + SPREAD565(t[r1 + i1]) * w11;
        uint32_t b = (uint32_t)(acc & 0x1FFFFFu), g = (uint32_t)((acc >> 21) & 0x3FFFFFu);
        uint32_t rr = (uint32_t)(acc >> 43);
        if (out565)
            return (((rr + 32768u) >> 16) << 11) | (((g + 32768u) >> 16) << 5) | ((b + 32768u) >> 16);
        /* 5/6-bit values (Q16) to 8 bits: x * 255 / 31 (63), rounded */
        return ((uint32_t)(((uint64_t)rr * 255u / 31u + 32768u) >> 16) << 16) |
               ((uint32_t)(((uint64_t)g * 255u / 63u + 32768u) >> 16) << 8) |
               (uint32_t)(((uint64_t)b * 255u / 31u + 32768u) >> 16);
    } else {
        const uint8_t *a = tex + 3 * (r0 + i0), *bq = tex + 3 * (r0 + i1);
        const uint8_t *c = tex + 3 * (r1 + i0), *d = tex + 3 * (r1 + i1);
        uint64_t rb = (((uint64_t)a[0] << 32) | a[2]) * w00 + (((uint64_t)bq[0] << 32) | bq[2]) * w10 +
                      (((uint64_t)c[0] << 32) | c[2]) * w01 + (((uint64_t)d[0] << 32) | d[2]) * w11;
        uint32_t g = a[1] * w00 + bq[1] * w10 + c[1] * w01 + d[1] * w11;
        uint32_t rr = (uint32_t)(((rb >> 32) + 32768u) >> 16), bb = (uint32_t)(((rb & 0xFFFFFFu) + 32768u) >> 16);
        uint32_t gg = (g + 32768u) >> 16;
        if (out565)
            return r_888_to_565(rr, gg, bb);
        return (rr << 16) | (gg << 8) | bb;
    }
}

R_ALWAYS_INLINE uint32_t modulate(uint32_t c, int32_t l_q16)
{
    uint32_t m = r_clamp255(l_q16 >> 16) + 1u;
    return ((((c >> 16) & 255u) * m >> 8) << 16) | ((((c >> 8) & 255u) * m >> 8) << 8) |
           ((c & 255u) * m >> 8);
}

/* An RGB565 texel times the intensity, straight to RGB565: each channel
 * c (l + 1) / 256 rounded (l clamped to 0..255), red and blue in one
 * multiply (red moved to bits 16..20: the products stay below 2^13, apart). */
R_ALWAYS_INLINE uint16_t modulate565(uint32_t c, int32_t l_q16)
{
    uint32_t m = r_clamp255(l_q16 >> 16) + 1u;
    uint32_t rb = (((c & 0xF800u) << 5) | (c & 0x1Fu)) * m + 0x00800080u;
    uint32_t g = ((c >> 5) & 0x3Fu) * m + 128u;
    return (uint16_t)(((rb >> 24) << 11) | ((g >> 8) << 5) | ((rb >> 8) & 0x1Fu));
}

R_ALWAYS_INLINE void put888(uint8_t *p, int of, uint32_t c)
{
    if (of == P565) {
        *(uint16_t *)(void *)p = r_888_to_565(c >> 16, (c >> 8) & 255u, c & 255u);
    } else {
        p[0] = (uint8_t)(c >> 16);
        p[1] = (uint8_t)(c >> 8);
        p[2] = (uint8_t)c;
    }
}

/* ---- Pixel loop -------------------------------------------------------------- */

/* n pixels; tf/of/bil/lit/depth/mask are constants in the instantiations
 * below. The texture's description comes in arguments: read once a row
 * loop, since the pixel stores could alias the renderer's fields. persp = 0:
 * ddu = ddv = 0 (no second differences to step). */
R_ALWAYS_INLINE void pixels(const uint8_t *tex, unsigned lw, uint32_t wm, int32_t hmax,
                            uint16_t *zb, uint8_t *p, int32_t n, uint32_t z, int32_t dz,
                            uint32_t u, int32_t du, int32_t ddu, int32_t v, int32_t dv,
                            int32_t ddv, int32_t l, int32_t dl, int tf, int of, int bil, int lit,
                            int depth, int mask)
{
    const int bpp = of == P565 ? 2 : 3;
    const uint32_t hm = (uint32_t)hmax;
    int32_t i;

    for (i = 0; i < n; i++) {
        uint32_t zz = z >> 15;
        if (!depth || zz < zb[i]) {
            if (depth)
                zb[i] = (uint16_t)zz;
            if (!bil && !lit && tf == of) {
                /* mask: the general path keeps degenerate input inside the
                 * texture; the fast path's bounds already do */
                size_t t = ((size_t)(((uint32_t)v >> R_TEXF) & (mask ? hm : ~0u)) << lw) +
                           ((u >> R_TEXF) & wm);
                if (of == P565) {
                    ((uint16_t *)(void *)p)[i] = ((const uint16_t *)(const void *)tex)[t];
                } else {
                    p[3 * i] = tex[3 * t];
                    p[3 * i + 1] = tex[3 * t + 1];
                    p[3 * i + 2] = tex[3 * t + 2];
                }
            } else {
                uint32_t c;
                if (bil && !lit && of == P565) {
                    ((uint16_t *)(void *)p)[i] = (uint16_t)bilinear(tex, tf, lw, wm, hmax, u, v, 1);
                    goto next;
                }
                if (!bil && lit && tf == P565 && of == P565) {
                    ((uint16_t *)(void *)p)[i] = modulate565(
                        ((const uint16_t *)(const void *)tex)[((((uint32_t)v >> R_TEXF) & (mask ? hm : ~0u)) << lw) |
                                                              ((u >> R_TEXF) & wm)], l);
                    goto next;
                }
                if (bil)
                    c = bilinear(tex, tf, lw, wm, hmax, u, v, 0);
                else
                    c = texel888(tex, tf, ((((uint32_t)v >> R_TEXF) & (mask ? hm : ~0u)) << lw) |
                                              ((u >> R_TEXF) & wm));
                if (lit)
                    c = modulate(c, l);
                put888(p + bpp * i, of, c);
            }
        }
    next:
        z += (uint32_t)dz;
        u += (uint32_t)du;
        du += ddu;
        v += dv;
        dv += ddv;
        if (lit)
            l += dl;
    }
}


/* ---- Knots and segments -------------------------------------------------------- */

/* The low 32 bits of p >> sh, 21 <= sh <= 31 (a texel coordinate: below
 * 2^32 for any triangle whose texture coordinates are in range): three
 * 32-bit instructions where a 64-bit shift takes six. */
R_ALWAYS_INLINE uint32_t r_shr_lo(int64_t p, unsigned sh)
{
#if MBC_DIV64_USE_SOFT
    return ((uint32_t)p >> sh) | ((uint32_t)((uint64_t)p >> 32) << (32u - sh));
#else
    return (uint32_t)((uint64_t)p >> sh);
#endif
}

/* The fast path's knot in factors of type r_kf: 32 bits on 32-bit cores
 * (32x32->64 multiplies), 64 elsewhere (where they cost nothing more); the
 * same values on both, because on that path (vsafe, n - 1 <= mlim) every
 * factor fits 32 bits: U, V < 2^30 inside the triangle, u < 2^31 texels
 * Q20, |w_x|, |U_x|, |V_x| < 2^31 and texel derivatives below 2^30 (the
 * set-up sends triangles beyond that to the general path), |a| <= 2^28
 * (mlim >= 1). */
#if MBC_DIV64_USE_SOFT
typedef int32_t r_kf;
#define R_KF_U(u) ((r_kf)(int32_t)(u))
R_ALWAYS_INLINE r_kf r_shr_kf(int64_t p, unsigned sh) { return (r_kf)r_shr_lo(p, sh); }
#else
typedef int64_t r_kf;
#define R_KF_U(u) ((r_kf)(u))
R_ALWAYS_INLINE r_kf r_shr_kf(int64_t p, unsigned sh) { return p >> sh; }
#endif

typedef struct knot {
    uint32_t rcp;     /* floor(2^53 / w) */
    uint32_t u;       /* texel Q20 (s repeat: mod 2^32 = mod the width) */
    int32_t v;        /* texel Q20, clamped inside the texture */
    int64_t u64;      /* u before the wrap, for the derivative */
} knot;

/* Exact u, v at a pixel from the depth (clamped) and the U, V planes there (e16). */
R_ALWAYS_INLINE void knot_at(const r_tctx *t, uint32_t z, int64_t ue, int64_t ve, knot *k)
{
    const int32_t vmax = ((t->hmax + 1) << R_TEXF) - 1 - VMARGIN;
    uint32_t w;
    int64_t vq;

    w = R_W_ONE - (uint32_t)(((uint64_t)z * t->zc) >> 33);
    k->rcp = r_rcp_q23(w);
    k->u64 = r_wmul(ue >> 16, k->rcp) >> t->shu;
    k->u = (uint32_t)k->u64;
    vq = r_wmul(ve >> 16, k->rcp) >> t->shv;
    k->v = (int32_t)(vq < VMARGIN ? VMARGIN : vq > vmax ? vmax : vq);
}

/* Bound of the Taylor error over k = m pixels, |s| m (a m)^2 (texels Q20),
 * against 2^-8 texel: s Q20 per pixel, a Q32 with |a m| <= 1/16. */
R_ALWAYS_INLINE int taylor_ok(int64_t su, int64_t sv, int64_t a, int32_t m)
{
    int64_t s = su < 0 ? -su : su, t = sv < 0 ? -sv : sv, e = ((a < 0 ? -a : a) * m) >> 16;
    if (t > s)
        s = t;
    return ((s * m) >> 8) * ((e * e) >> 16) <= ((int64_t)1 << 20); /* Q28 */
}

/* Taylor steps of a segment of m + 1 pixels from knot k: u += du, du += ddu.
 * Returns 0 (nothing set) when the segment is too long for the error bound
 * or v would leave the texture at its end. */
R_ALWAYS_INLINE int segment(const r_tctx *t, const knot *k, int32_t m,
                            int32_t *du, int32_t *ddu, int32_t *dv, int32_t *ddv)
{
    const int32_t vmax = ((t->hmax + 1) << R_TEXF) - 1 - VMARGIN;
    int64_t a = ((int64_t)t->wx * k->rcp) >> 23;  /* w_x / w, Q32 per pixel */
    int64_t su, sv, sau, sav, vend;

    if ((a < 0 ? -a : a) * m > ((int64_t)1 << 28))
        return 0; /* |a k| > 1/16 */
    su = (r_wmul(t->ux_q28, k->rcp) >> t->shu) - (r_wmul(k->u64, a) >> 32);
    sv = (r_wmul(t->vx_q28, k->rcp) >> t->shv) - (r_wmul(k->v, a) >> 32);
    if (!taylor_ok(su, sv, a, m))
        return 0;
    sau = r_wmul(su, a) >> 32;
    sav = r_wmul(sv, a) >> 32;
    vend = r_wadd(k->v, r_wmul(sv - sav * m, m));
    if (vend < VMARGIN || vend > vmax)
        return 0;
    *du = (int32_t)(su - sau);
    *ddu = (int32_t)(-2 * sau);
    *dv = (int32_t)(sv - sav);
    *ddv = (int32_t)(-2 * sav);
    return 1;
}

/* ---- raster_general.c ------------------------------------------------------------- */
/* The general span: segments of at most R_SEG + 1 pixels, halved until the
 * Taylor bound holds, down to single exact pixels; the modes at run time. */
void r_span_general(const mbc_render *r, const r_tctx *t, uint16_t *zb, uint8_t *p, int32_t n,
                    uint32_t z, int64_t ue, int64_t ve, int32_t l);
/* Untextured rows (RGB565, RGB888; without depth test: test modes). */
void r_flat5(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat8(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat5nd(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat8nd(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);

#endif
