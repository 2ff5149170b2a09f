/* Texture piece geometry, prediction and reconstruction: see bs_texture.h. */
#include "bs_texture.h"

void bs_tex_piece_geom(uint32_t w, uint32_t h, uint32_t piece, bs_tex_piece *g)
{
    uint32_t nbx = w / 32u, nby = h / 32u, layer = 0, first = 0, bx, by;
    /* layer L has (w/32 << L) x (h/32 << L) blocks of 4 x 4 samples */
    while (layer < 3 && piece - first >= (nbx << layer) * (nby << layer)) {
        first += (nbx << layer) * (nby << layer);
        layer++;
    }
    bx = (piece - first) % (nbx << layer);
    by = (piece - first) / (nbx << layer);
    g->layer = layer;
    g->spacing = 8u >> layer;
    g->x = bx * 4u * g->spacing;
    g->y = by * 4u * g->spacing;
    g->parent = 0;
    if (layer > 0) {
        uint32_t pfirst = 0, l;
        for (l = 0; l + 1 < layer; l++)
            pfirst += (nbx << l) * (nby << l);
        g->parent = pfirst + (by / 2u) * (nbx << (layer - 1)) + bx / 2u;
    }
}

void bs_tex_predict(const bs_tex_piece *g, unsigned s, const int32_t rec[16][3],
                    const uint16_t *tex, uint32_t w, int32_t pred[3])
{
    unsigned sx = s % 4u, sy = s / 4u, k;
    if (g->layer > 0) {
        bs_tex_expand565(tex[(g->y + sy * g->spacing) * w + g->x + sx * g->spacing], pred);
        return;
    }
    for (k = 0; k < 3; k++) {
        if (sx > 0 && sy > 0)
            pred[k] = (rec[s - 1][k] + rec[s - 4][k] + 1) >> 1;
        else if (sx > 0)
            pred[k] = rec[s - 1][k];
        else if (sy > 0)
            pred[k] = rec[s - 4][k];
        else
            pred[k] = 128;
    }
}

static int32_t clamp255(int32_t v)
{
    return v < 0 ? 0 : v > 255 ? 255 : v;
}

void bs_tex_reconstruct(const int32_t pred[3], const int32_t q[3], int32_t sy, int32_t sc,
                        int32_t out[3])
{
    int32_t dg = q[0] * sy;
    out[1] = clamp255(pred[1] + dg);
    out[0] = clamp255(pred[0] + dg + q[1] * sc);
    out[2] = clamp255(pred[2] + dg + q[2] * sc);
}

void bs_tex_put(const bs_tex_piece *g, unsigned s, uint16_t *tex, uint32_t w, const int32_t rgb[3])
{
    uint32_t x0 = g->x + (s % 4u) * g->spacing, y0 = g->y + (s / 4u) * g->spacing, x, y;
    uint16_t t = bs_tex_pack565(rgb);
    for (y = 0; y < g->spacing; y++)
        for (x = 0; x < g->spacing; x++)
            tex[(y0 + y) * w + x0 + x] = t;
}
