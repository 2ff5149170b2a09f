/* Texels and pixel formats shared by the rasteriser's textured rows
 * (raster_rows.h, instantiated by raster_span_std.c, built for speed on the
 * firmware, and raster_span.c) and its untextured ones (raster_flat.c,
 * built for size): raster_rows.h describes the perspective method. */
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

/* ---- Rows -------------------------------------------------------------------------- */

/* The columns [*x0, *x1] of a row between its left and right edge (r_edge.x
 * of each at the row), clipped to the screen's 0..wmax; none if *x0 > *x1. */
R_ALWAYS_INLINE void r_row_cols(int64_t xl, int64_t xr, int32_t wmax, int32_t *x0, int32_t *x1)
{
    *x0 = (int32_t)(xl >> 48);
    *x1 = (int32_t)(xr >> 48) - 1;
    if (*x0 < 0)
        *x0 = 0;
    if (*x1 > wmax)
        *x1 = wmax;
}

/* ---- raster_flat.c ---------------------------------------------------------------- */
/* Untextured rows (RGB565, RGB888; without depth test: test modes). */
void r_flat5(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat8(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat5nd(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);
void r_flat8nd(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb);

#endif
