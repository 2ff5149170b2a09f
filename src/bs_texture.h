/* Spherical texture pieces (docs/bitstream.md "Texture"): geometry of the
 * 4-layer pyramid, prediction and reconstruction of samples, RGB565 texels.
 * Shared by the parser and the writer so that both reconstruct the same
 * texture bit for bit. Integer only, a few operations per texel. */
#ifndef MBC_BS_TEXTURE_H
#define MBC_BS_TEXTURE_H

#include <stdint.h>

typedef struct bs_tex_piece {
    uint32_t layer;             /* 0..3 */
    uint32_t spacing;           /* texels per sample side: 8 >> layer */
    uint32_t x, y;              /* top-left texel of the block */
    uint32_t parent;            /* piece number of the parent block (layer > 0) */
} bs_tex_piece;

/* Piece number -> block (piece < bs_tex_piece_total(w, h)). */
void bs_tex_piece_geom(uint32_t w, uint32_t h, uint32_t piece, bs_tex_piece *g);

static inline void bs_tex_expand565(uint16_t t, int32_t rgb[3])
{
    int32_t r = (t >> 11) & 31, g = (t >> 5) & 63, b = t & 31;
    rgb[0] = (r << 3) | (r >> 2);
    rgb[1] = (g << 2) | (g >> 4);
    rgb[2] = (b << 3) | (b >> 2);
}
static inline uint16_t bs_tex_pack565(const int32_t rgb[3])
{
    return (uint16_t)(((rgb[0] >> 3) << 11) | ((rgb[1] >> 2) << 5) | (rgb[2] >> 3));
}

/* Prediction of sample s (0..15, raster in the 4x4 block): layer 0 from
 * the block's samples decoded so far (rec, 8-bit RGB), layer > 0 from the
 * texel the parent layer left at the sample's top-left corner. */
void bs_tex_predict(const bs_tex_piece *g, unsigned s, const int32_t rec[16][3],
                    const uint16_t *tex, uint32_t w, int32_t pred[3]);
/* G = pG + qG sy; R = pR + qG sy + qR sc; B = pB + qG sy + qB sc; clamped 0..255. */
void bs_tex_reconstruct(const int32_t pred[3], const int32_t q[3], int32_t sy, int32_t sc,
                        int32_t out[3]);
/* Fill the spacing x spacing square of sample s with the RGB565 colour. */
void bs_tex_put(const bs_tex_piece *g, unsigned s, uint16_t *tex, uint32_t w, const int32_t rgb[3]);

#endif
