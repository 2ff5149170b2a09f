/* Untextured rows (docs/rendering.md: before the first texture arrives, and
 * the test modes), built for size on the firmware (-Os; raster_span_std.c's
 * textured rows are built for speed). */
#include "raster_pixels.h"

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
        int32_t x0, x1;
        r_row_cols(le->x, re->x, wmax, &x0, &x1);
        if (x0 <= x1) {
            uint32_t z = r_z_at(t, x0 - t->p.c0, row - t->p.r0);
            int32_t l = r_l_at(t, x0 - t->p.c0, row - t->p.r0);
            for (i = x0; i <= x1; i++) {
                uint32_t zz = z >> 15;
                if (!depth || zz < zrow[i]) {
                    if (depth)
                        zrow[i] = (uint16_t)zz;
                    put888(prow + bpp * i, of, modulate(c0, l));
                }
                z += (uint32_t)t->p.dz_q15;
                l += t->p.dl_q16;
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

#define FLAT(name, of, depth)                                                                  \
    void name(const mbc_render *r, const r_tctx *t, r_edge *le, r_edge *re, int32_t ra, int32_t rb) \
    {                                                                                          \
        flat_rows(r, t, le, re, ra, rb, of, depth);                                            \
    }
#if EN_O5
FLAT(r_flat5, P565, 1)
#endif
#if EN_O8
FLAT(r_flat8, P888, 1)
#endif
#if EN_TM
FLAT(r_flat5nd, P565, 0)
FLAT(r_flat8nd, P888, 0)
#endif
