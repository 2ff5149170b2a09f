/* The rasteriser's rare paths (docs/rendering.md), built for size on the
 * firmware (-Os; raster_span.c's fast rows are built for speed): spans the
 * fast path cannot take (segments longer than the triangle's bound allows,
 * v near the texture's top or bottom, a failed Taylor bound; a few percent
 * of the spans) and untextured rows (no texture yet). */
#include "raster_pixels.h"

/* The general span: segments of at most R_SEG + 1 pixels, halved until the
 * bound holds, down to single exact pixels. Run-time modes (rare path). */
void r_span_general(const mbc_render *r, const r_tctx *t, uint16_t *zb, uint8_t *p, int32_t n,
                    uint32_t z, int64_t ue, int64_t ve, int32_t l)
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
        /* the segment's depth starts clamped as on the fast path: a pixel
         * whose depth rounds below the near plane is drawn at 0, not dropped */
        pixels((const uint8_t *)r->tex.texels, r->tex.log2_width, r->tex.width - 1u,
               (int32_t)r->tex.height - 1, zb, p, m + 1, r_z_clamp(z), t->dz_q15, k.u, du, ddu, k.v,
               dv, ddv, l, t->dl_q16, tf, of, bil, lit, depth, 1);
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
