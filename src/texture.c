/* Texture description (include/mbc/render.h): power-of-two sizes so that s
 * repeats with a mask; the texel fetches and the bilinear filter live with
 * the pixel loops (raster_pixels.h, raster_rows.h) so that they inline. */
#include <stdint.h>

#include "mbc/error.h"
#include "mbc/render.h"

static int log2_exact(unsigned n)
{
    int k = 0;
    if (n == 0 || (n & (n - 1)) != 0)
        return -1;
    while ((1u << k) != n)
        k++;
    return k;
}

int mbc_texture_init(mbc_texture *t, const void *texels, unsigned width, unsigned height,
                     unsigned format)
{
    int lw = log2_exact(width), lh = log2_exact(height);

    if (!t || !texels || format > MBC_PIX_RGB888 || lw < 0 || lh < 0 ||
        width > MBC_RENDER_MAX_TEX || height > MBC_RENDER_MAX_TEX)
        return MBC_EINVAL;
    if (format == MBC_PIX_RGB565 && ((uintptr_t)texels & 1u) != 0)
        return MBC_EALIGN;
    t->texels = texels;
    t->width = (uint16_t)width;
    t->height = (uint16_t)height;
    t->format = (uint8_t)format;
    t->log2_width = (uint8_t)lw;
    t->log2_height = (uint8_t)lh;
    return MBC_OK;
}
