/* Textured rows for any texture size, the untextured and test-mode ones,
 * and the table that picks a frame's row filler (docs/rendering.md). The
 * filler's body is in raster_rows.h; the copies for the codec's 256 x 128
 * texture are in raster_span_std.c. */
#define TEX_VARIANT(name, tf, of, bil, lit)                                                  \
    static void name(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, \
                     int32_t rb)                                                             \
    {                                                                                        \
        tex_rows(r, t, le, re, ra, rb, tf, of, bil, lit, 1, 0);                              \
    }                                                                                        \
    R_ROWS_STD(name);
#include "raster_rows.h"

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
