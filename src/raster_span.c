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
#include "render_internal.h"

#if defined(__GNUC__)
#define R_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define R_ALWAYS_INLINE static inline
#endif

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

/* The general span: segments of at most R_SEG + 1 pixels, halved until the
 * bound holds, down to single exact pixels. Run-time modes (rare path). */
static void span_general(const mbc_render *r, const r_tctx *t, uint16_t *zb, uint8_t *p,
                         int32_t n, uint32_t z, int64_t ue, int64_t ve, int32_t l)
{
    /* the modes a build keeps (the others fold away) */
    const int tf = !EN_T8 ? P565 : !EN_T5 ? P888 : r->tex.format;
    const int of = !EN_O8 ? P565 : !EN_O5 ? P888 : r->format;
    const int lit = !EN_UL ? 1 : !EN_LI ? 0 : r->lit;
    const int bil = EN_BI && (r->params.flags & MBC_RENDER_BILINEAR) != 0;
    const int depth = !EN_TM || (r->params.flags & MBC_RENDER_NO_DEPTH) == 0;
    const unsigned bpp = of == P565 ? 2u : 3u;

    while (n > 0) {
        int32_t m = n - 1 > R_SEG ? R_SEG : n - 1, du = 0, ddu = 0, dv = 0, ddv = 0;
        knot k;
        knot_at(t, r_z_clamp(z), ue, ve, &k);
        while (m > 0 && !segment(t, &k, m, &du, &ddu, &dv, &ddv))
            m >>= 1;
        if (m == 0)
            du = ddu = dv = ddv = 0;
        pixels((const uint8_t *)r->tex.texels, r->tex.log2_width, r->tex.width - 1u,
               (int32_t)r->tex.height - 1, zb, p, m + 1, z, t->dz_q15, k.u, du, ddu, k.v, dv,
               ddv, l, t->dl_q16, tf, of, bil, lit, depth, 1);
        m++;
        n -= m;
        zb += m;
        p += (size_t)m * bpp;
        z += (uint32_t)(t->dz_q15 * m);
        l += t->dl_q16 * m;
        ue = r_wadd(ue, r_wmul(t->ux, m));
        ve = r_wadd(ve, r_wmul(t->vx, m));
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
        span_general(r, t, zb, p, n, zs, ue, ve, l);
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
                span_general(r, t, zb, p, n, zs, ue, ve, l);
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

/* Untextured rows: colour times intensity. */
R_ALWAYS_INLINE void flat_rows(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re,
                               int32_t ra, int32_t rb, int of, int depth)
{
    const uint8_t *col = r->params.colour_rgb;
    const uint32_t c0 = ((uint32_t)col[0] << 16) | ((uint32_t)col[1] << 8) | col[2];
    const int32_t wmax = (int32_t)r->width - 1;
    const int bpp = of == P565 ? 2 : 3;
    uint16_t *zrow = t->zrow;
    uint8_t *prow = t->prow;
    int32_t row, i;

    for (row = ra;; row++) {
        int32_t x0 = (int32_t)(le->x >> 48), x1 = (int32_t)(re->x >> 48) - 1;
        if (x0 < 0)
            x0 = 0;
        if (x1 > wmax)
            x1 = wmax;
        if (x0 <= x1) {
            uint32_t z = r_z_at(t, x0 - t->c0, row - t->r0);
            int32_t l = r_l_at(t, x0 - t->c0, row - t->r0);
            for (i = x0; i <= x1; i++) {
                uint32_t zz = z >> 15;
                if (!depth || zz < zrow[i]) {
                    if (depth)
                        zrow[i] = (uint16_t)zz;
                    put888(prow + bpp * i, of, modulate(c0, l));
                }
                z += (uint32_t)t->dz_q15;
                l += t->dl_q16;
            }
        }
        if (row == rb)
            return;
        le->x += le->dx;
        re->x += re->dx;
        zrow += r->width;
        prow += t->stride;
    }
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
#define FLAT(name, of, depth)                                                               \
    static void name(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, \
                     int32_t rb)                                                            \
    {                                                                                       \
        flat_rows(r, t, le, re, ra, rb, of, depth);                                         \
    }
#if EN_O5
FLAT(flat5, P565, 1)
#else
#define flat5 ((r_rows_fn)0)
#endif
#if EN_O8
FLAT(flat8, P888, 1)
#else
#define flat8 ((r_rows_fn)0)
#endif
#if EN_TM
FLAT(flat5nd, P565, 0)
FLAT(flat8nd, P888, 0)
#else
#define count_rows ((r_rows_fn)0)
#define tex_nodepth ((r_rows_fn)0)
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
