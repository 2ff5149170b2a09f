/* Internal state and helpers of the rendering engine (include/mbc/render.h,
 * docs/rendering.md), shared by src/render*.c, src/raster*.c, src/texture*.c.
 *
 * Fixed-point formats (suffix = fractional bits):
 *   x_q8, y_q8   screen position, 1/256 pixel (OSMesa/llvmpipe snap to 1/256)
 *   w_q30        D / z_E in Q2.30: 1.0 at the near plane, D/F at the far plane
 *   z_q15        window depth z_S * 65535 in Q15 (z16 = z_q15 >> 15), linear
 *                in screen space
 *   u, v         texture coordinates Q0.16 of the texture size (u + 65536 per
 *                seam bit); U_q28 = u * w, V_q28 = v * w (linear in screen)
 *   u, v (loop)  texel coordinates in the span loops: texels Q12.20 (R_TEXF)
 *   l_q16        intensity 0..255 with 16 fractional bits
 *   *_e16        plane values and gradients with 16 extra fractional bits
 *                (the U, V planes; depth and light planes are 32-bit)
 *   edges        x_edge - 0.5 pixel in Q16.48 (raster_setup.c) */
#ifndef MBC_RENDER_INTERNAL_H
#define MBC_RENDER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/render.h"

/* Helpers of the per-pixel and per-triangle loops: inlined whatever the
 * optimisation level (-Os, the firmware's, would call them). */
#if defined(__GNUC__)
#define R_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define R_ALWAYS_INLINE static inline
#endif
#include "div64.h"

/* Modes a build keeps. A firmware drops the row fillers it does not use
 * (raster_rows.h, raster_span*.c: each is ~1-3 KB of Thumb-2), and the band clear its output
 * format does not need (render_band.c), with -DMBC_RENDER_NO_TEX565,
 * _NO_TEX888, _NO_OUT565, _NO_OUT888, _NO_BILINEAR, _NO_LIGHT, _NO_UNLIT or
 * _NO_TEST_MODES; mbc_render_begin() then answers MBC_EUNSUPPORTED for
 * those modes. */
#if defined(MBC_RENDER_NO_TEX565)
#define EN_T5 0
#else
#define EN_T5 1
#endif
#if defined(MBC_RENDER_NO_TEX888)
#define EN_T8 0
#else
#define EN_T8 1
#endif
#if defined(MBC_RENDER_NO_OUT565)
#define EN_O5 0
#else
#define EN_O5 1
#endif
#if defined(MBC_RENDER_NO_OUT888)
#define EN_O8 0
#else
#define EN_O8 1
#endif
#if defined(MBC_RENDER_NO_BILINEAR)
#define EN_BI 0
#else
#define EN_BI 1
#endif
#if defined(MBC_RENDER_NO_LIGHT)
#define EN_LI 0
#else
#define EN_LI 1
#endif
#if defined(MBC_RENDER_NO_UNLIT)
#define EN_UL 0
#else
#define EN_UL 1
#endif
/* MBC_RENDER_NO_TEST_MODES: no MBC_RENDER_COUNT and no MBC_RENDER_NO_DEPTH
 * (test and overlay modes; the decoder uses neither) */
#if defined(MBC_RENDER_NO_TEST_MODES)
#define EN_TM 0
#else
#define EN_TM 1
#endif

#define R_SUB 8                          /* sub-pixel bits */
#define R_ONE (1 << R_SUB)               /* one pixel in Q8 */
#define R_HALF (1 << (R_SUB - 1))        /* pixel centre offset */
#define R_TEXF 20                        /* texel fraction bits in span loops */
#define R_W_ONE ((uint32_t)1 << 30)      /* w at the near plane */
#define R_ZMAX_Q15 ((uint32_t)65535 << 15)

/* Outcodes (vclip bits 0..5); bit 7 of vclip is bit 16 of u for pool vertices. */
enum { R_OUT_NEAR = 1, R_OUT_FAR = 2, R_OUT_LEFT = 4, R_OUT_RIGHT = 8, R_OUT_TOP = 16,
       R_OUT_BOTTOM = 32, R_OUT_MASK = 63, R_U_HI = 128 };

typedef struct r_vert {
    int32_t x_q8, y_q8;   /* valid when the vertex is inside all planes */
    uint32_t w_q30;
} r_vert;

/* A mesh of the frame. Kept triangles refer to its arrays (the caller's,
 * valid until the frame's last band) instead of copying them: a kept
 * triangle costs 5 bytes (reference, bucket, order), a vertex 14. */
typedef struct r_mesh {
    const uint16_t *tris;       /* 3 a triangle, indices < vcount */
    const uint8_t *tri_flags;   /* 1 a triangle, or NULL */
    const uint16_t *uv;         /* 2 a vertex, or NULL (untextured frame) */
    uint32_t vbase, vcount;     /* its vertex slots */
    uint32_t tbase;             /* reference of its triangle 0 */
} r_mesh;
#define R_MAX_MESHES MBC_RENDER_MAX_MESHES
/* Triangle references: tbase + i for triangle i of a mesh, R_REF_POOL + j
 * for fan triangle j of the clip pool (corners in ptri[j]). */
#define R_REF_POOL (65535u - MBC_RENDER_CLIP_POOL)

enum { R_IDLE = 0, R_FRAME = 1, R_BANDS = 2 };

/* Buckets of the first-row sort; its counters (uint16_t) use the start of
 * the band memory, which is therefore at least this many counters long. */
#define R_SORT_BUCKETS 256u

/* The texture constants the textured spans of any texture size read, set
 * once a frame (mbc_render_begin). */
typedef struct r_tconst {
    uint32_t wm;                        /* width - 1 */
    int32_t hmax;                       /* height - 1 */
    uint8_t lw;                         /* log2 width */
    uint8_t shu, shv;                   /* 21 - lw, 21 - lh: the texel of a Q21 coordinate */
    uint8_t bsh[2];                     /* 33 - lw, 33 - lh: texels Q20 of a Q53 product */
} r_tconst;

struct r_tctx;
struct r_edge;
struct r_cont;

struct mbc_render {
    /* configuration */
    uint16_t width, height, band_lines;
    uint8_t format, bpp;
    uint32_t max_vertices;      /* mesh vertex slots; the clip pool follows */
    uint32_t max_triangles;
    /* camera (mbc_render_set_camera) */
    mbc_render_camera cam;
    int32_t mx_q16, my_q16;     /* pixels per eye unit at z_E = D: (W/2)/h_x, (H/2)/h_y */
    int32_t gx_q16, gy_q16;     /* guard planes |x_E| <= gx z_E, |y_E| <= gy z_E */
    int32_t gxo_q8, gyo_q8;     /* the same in pixels from the centre, Q8 */
    int64_t zk;                 /* z_q15 = ((2^30 - w) * zk) >> 31 */
    uint32_t zc;                /* w_q30 = 2^30 - ((z_q15 * zc) >> 33); < 2^32 for F <= 256 D */
    /* frame */
    mbc_render_params params;
    mbc_texture tex;
    r_tconst tk;                /* textured frames: what the spans need of tex */
    uint8_t state;
    uint8_t aborted;            /* mbc_render_abort ended the frame: the next band call says DONE */
    uint8_t textured, lit, sort_shift;
    void (*rows)(const struct mbc_render *r, const struct r_tctx *t, struct r_edge *left,
                 struct r_edge *right, int32_t ra, int32_t rb);
                                /* row filler of this frame's mode (raster_span.c) */
    uint32_t nvert;             /* mesh vertices used */
    uint32_t npool;             /* clip pool vertices used */
    uint32_t ntri;
    mbc_render_stats stats;
    /* band loop */
    uint32_t band_y;            /* first row of the next band */
    uint32_t cursor;            /* next entry of order[] to activate */
    uint32_t nactive;
    volatile uint8_t busy[2];
    uint8_t next_buf, nbufs, whole_frame;
    /* output */
    uint8_t *buf[2];
    size_t stride;
    mbc_render_band_fn band_fn;
    void *user;
    /* arrays in the caller's memory */
    uint16_t *zbuf;             /* width * band_lines */
    r_vert *vert;               /* max_vertices + MBC_RENDER_CLIP_POOL */
    uint8_t *vlight;
    uint8_t *vclip;
    uint16_t *ref;              /* max_triangles kept triangles: references */
    uint8_t *bucket;            /* their first pixel row (clamped to 0) >> sort_shift,
                                   < R_SORT_BUCKETS */
    uint16_t *order;            /* kept triangles sorted by bucket */
                                /* (the triangles overlapping the current band,
                                   order[0..nactive), live in the front of
                                   order that activation has consumed) */
    struct r_cont *cont;        /* MBC_RENDER_SETUP_CACHE set-ups of continuing triangles */
    uint32_t ncont;             /* valid for the first ncont active triangles of the band */
    /* meshes and the clip pool's triangles and texture coordinates */
    uint32_t nmesh, nref;       /* meshes added; references handed out */
    r_mesh mesh[R_MAX_MESHES];
    uint32_t nptri;
    uint16_t ptri[MBC_RENDER_CLIP_POOL][3];     /* vertex slots */
    uint16_t puv[MBC_RENDER_CLIP_POOL][2];      /* u, v of pool vertex j */
};

/* One band being rasterised: where its pixels and depths go. */
typedef struct r_band {
    uint8_t *pix;               /* row 0 of the band */
    size_t stride;
    uint16_t *zb;               /* row 0 of the band's z-buffer (width a row) */
    int32_t y0, y1;             /* rows [y0, y1) */
} r_band;

/* A triangle edge being walked (raster_setup.c): x_edge(Y) - 0.5 pixel plus
 * a ceiling bias, Q48 pixels; the first column right of it is x >> 48. */
typedef struct r_edge {
    int64_t x, dx;
} r_edge;

/* A triangle being rasterised (raster_setup.c -> raster_rows.h). Attribute
 * planes A(col, row) = A + dAx (col - c0) + dAy (row - r0) at pixel
 * centres, (c0, r0) the pixel of the top corner: U = u w and V = v w in
 * Q30 of the texture size, depth z_q15 and light l_q16, each a 32-bit
 * value and rounded gradients, evaluated modulo 2^32 (exact wherever the
 * true value is in range; see r_z_at). */
typedef struct r_planes {
    uint32_t u_q30, v_q30;              /* U = u w, V = v w: Q30 of the texture size */
    int32_t ux_q30, uy_q30, vx_q30, vy_q30;
    int32_t c0, r0;
    uint32_t z_q15;
    int32_t dz_q15, zy_q15;             /* per pixel along a row, a column */
    int32_t l_q16, dl_q16, ly_q16;
} r_planes;
typedef struct r_tctx {
    r_planes p;                         /* the triangle's own values: what the set-up cache keeps */
    /* the band's rows */
    uint16_t *zrow;                     /* depth row of the first row */
    uint8_t *prow;                      /* pixel row of the first row */
    size_t stride;
} r_tctx;

/* A triangle that continues into the next band, as the set-up left it at
 * the end of this one (raster_setup.c): set-ups saved for the next band in
 * the renderer's continuation cache (its planes as a struct of words, which
 * copies well: R_COPY_PLANES in raster_setup.c). */
typedef struct r_cont {
    r_planes p;                         /* its planes (the band's rows are set again) */
    r_edge el, es;                      /* long and short edge at the band's last row */
    int32_t midl, bot;                  /* last rows of the upper part and of the triangle */
    uint16_t ref;                       /* the triangle, or R_NO_REF */
    uint16_t i1, i2;                    /* vertex slots of the middle and bottom corners */
    uint8_t mid_left, lower;            /* es is v1-v2 (lower part) */
} r_cont;
#define R_NO_REF 0xFFFFu                /* above every reference (< R_REF_POOL + the pool) */

/* Rows [ra, rb] of a triangle between two edges (raster_rows.h). */
typedef void (*r_rows_fn)(const struct mbc_render *r, const r_tctx *t, r_edge *left,
                          r_edge *right, int32_t ra, int32_t rb);

/* A plane (value at the reference pixel, x and y gradients) at pixel
 * offsets (dx, dy) from that pixel, modulo 2^32: exact wherever the true
 * value is in range; the products that only a degenerate sliver's
 * gradients could overflow wrap (garbage there, never undefined
 * behaviour). */
static inline uint32_t r_plane32_at(uint32_t a, int32_t ax, int32_t ay, int32_t dx, int32_t dy)
{
    return a + (uint32_t)ax * (uint32_t)dx + (uint32_t)ay * (uint32_t)dy;
}
/* Depth at (dx, dy), and the same clamped to [0, R_ZMAX_Q15] (values a
 * rounding below 0 wrap to the top). */
static inline uint32_t r_z_at(const r_tctx *t, int32_t dx, int32_t dy)
{
    return r_plane32_at(t->p.z_q15, t->p.dz_q15, t->p.zy_q15, dx, dy);
}
static inline uint32_t r_z_clamp(uint32_t z)
{
    return z <= R_ZMAX_Q15 ? z : z >= 0xC0000000u ? 0u : R_ZMAX_Q15;
}
/* Light (Q16) at (dx, dy). */
static inline int32_t r_l_at(const r_tctx *t, int32_t dx, int32_t dy)
{
    return (int32_t)r_plane32_at((uint32_t)t->p.l_q16, t->p.dl_q16, t->p.ly_q16, dx, dy);
}

/* ---- Per-pixel reciprocal ---------------------------------------------------- */
/* 1/w' in Q23 (w' = w / 2^30, w in [2^22, 2^30]) to 16 bits: w normalised
 * to v = w 2^s (top bit set), its top 16 bits vh in [2^15, 2^16), and
 *   r = floor((2^32 - 1) / vh) 2^(5 + s),
 * so 2^53 (1 - 2^-16) < r w < 2^53 (1 + 2^-15) (tests/test_fixed.c), r is
 * non-increasing in w, and r < 2^31 (an int32). One 32/32 division, which every core
 * the receiver targets has (Cortex-M3 and up, x86-64), where the exact
 * floor(2^53 / w) of sessions 2-8 needed a 64/32 one, about 30 Thumb-2
 * instructions of 16-bit digits on a core without it: M4 -0.11 M
 * instructions a frame, x86-64 +5 % (its 64-bit divider was one
 * instruction; the normalisation costs it seven). So u, v are within a
 * relative 2^-15: at most 1/64 texel at u = 2 widths (the seam's) of a
 * 256-texel texture, 0.0094 measured (tests/test_render_persp.c). */
static inline uint32_t r_rcp_q23(uint32_t w_q30)
{
    const int s = mbc_clz32(w_q30);
    return (0xFFFFFFFFu / ((w_q30 << s) >> 16)) << (5 + s);
}

/* ---- Pixel formats ----------------------------------------------------------- */
/* (R_ALWAYS_INLINE: they sit in the per-pixel loops, where -Os would call them) */
/* Texture coordinates of a mesh triangle's corners idx (uv: 2 a vertex, not
 * NULL): u with the seam correction (+1 texture width for MBC_UV_SEAM(k)) and
 * the pole one (the mean of the other two corners, MBC_UV_POLE_MASK: 1..3),
 * and v. Used by the set-up and, for triangles to clip, by add_mesh. */
R_ALWAYS_INLINE void r_corner_uv(const uint16_t *uv, const uint16_t idx[3], uint32_t flags, int32_t u[3],
                              int32_t v[3])
{
    int k;
    /* written out: -Os keeps a three-pass loop (M4 -5 K a frame) */
    u[0] = uv[2u * idx[0]];
    v[0] = uv[2u * idx[0] + 1u];
    u[1] = uv[2u * idx[1]];
    v[1] = uv[2u * idx[1] + 1u];
    u[2] = uv[2u * idx[2]];
    v[2] = uv[2u * idx[2] + 1u];
    if (!flags)
        return;                     /* most triangles: no seam, no pole */
    for (k = 0; k < 3; k++)
        u[k] += (int32_t)((flags >> k) & 1u) * 65536;
    if (flags & MBC_UV_POLE_MASK) {
        int q = (int)((flags & MBC_UV_POLE_MASK) >> 3) - 1;
        u[q] = (u[(q + 1) % 3] + u[(q + 2) % 3]) / 2;
    }
}

R_ALWAYS_INLINE uint32_t r_565_to_888(uint16_t c)
{
    uint32_t r = (c >> 11) & 31u, g = (c >> 5) & 63u, b = c & 31u;
    return ((r << 3 | r >> 2) << 16) | ((g << 2 | g >> 4) << 8) | (b << 3 | b >> 2);
}
/* Rounded to nearest: round(c * 31 / 255) etc. */
R_ALWAYS_INLINE uint16_t r_888_to_565(uint32_t r, uint32_t g, uint32_t b)
{
    return (uint16_t)((((r * 249u + 1014u) >> 11) << 11) | (((g * 253u + 505u) >> 10) << 5) |
                      ((b * 249u + 1014u) >> 11));
}

/* ---- Functions between files --------------------------------------------- */
/* render_clip.c: clip a triangle whose corners are outside some plane and
 * store the fan. eye: 3 positions; u (with seam/pole applied), v, light. */
void r_clip_triangle(mbc_render *r, const mbc_q16_t eye[3][3], const int32_t u[3],
                     const int32_t v[3], const int32_t l[3]);
/* raster_setup.c: rasterise rows [band->y0, band->y1) of a triangle; returns
 * R_KEEP when it has rows below the band (keep it active), plus R_SET_UP
 * when it was set up (not continued from the cache). `in`, unless NULL,
 * may hold its set-up from the band above (used if in->ref == ref); `out`,
 * unless NULL, receives the set-up for the next band when it continues
 * (out may be in). */
enum { R_KEEP = 1, R_SET_UP = 2 };
int r_raster_triangle(const mbc_render *r, uint32_t ref, const r_band *band, const r_cont *in,
                      r_cont *out);
/* raster_setup.c: the corners of kept triangle k (0 <= k < ntri) as the
 * set-up sees them: vertex slots, and in textured frames u (seam and pole
 * corrections applied) and v. 0 if it is skipped. For tests. */
int r_kept_corners(const mbc_render *r, uint32_t k, int idx[3], int32_t u[3], int32_t v[3]);
/* raster_span.c: set r->rows for the frame's parameters. */
/* The row filler for the frame's modes (raster_span.c); std_ok = 0 (tests)
 * keeps the one for any texture size when the codec's also applies. */
void r_pick_rows(mbc_render *r, int std_ok);

#endif
