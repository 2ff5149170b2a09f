/* Host image files: PNG through libpng, PPM and Y4M by hand (both are a
 * header line plus raw samples). */
#include "image_io.h"

#include <png.h>
#include <stdlib.h>
#include <string.h>

int img_write_png(const char *path, const uint8_t *rgb, int w, int h)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)w;
    img.height = (png_uint_32)h;
    img.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&img, path, 0, rgb, w * 3, NULL)) {
        fprintf(stderr, "%s: cannot write PNG: %s\n", path, img.message);
        png_image_free(&img);
        return -1;
    }
    return 0;
}

int img_read_png(const char *path, uint8_t **rgb, int *w, int *h)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    *rgb = NULL;
    if (!png_image_begin_read_from_file(&img, path)) {
        fprintf(stderr, "%s: cannot read PNG: %s\n", path, img.message);
        return -1;
    }
    img.format = PNG_FORMAT_RGB;
    if (img.width == 0 || img.height == 0 || img.width > 8192 || img.height > 8192) {
        fprintf(stderr, "%s: PNG size %ux%u outside 1..8192\n", path, img.width, img.height);
        png_image_free(&img);
        return -1;
    }
    *rgb = malloc(PNG_IMAGE_SIZE(img));
    if (!*rgb || !png_image_finish_read(&img, NULL, *rgb, 0, NULL)) {
        fprintf(stderr, "%s: cannot decode PNG: %s\n", path, img.message);
        free(*rgb);
        *rgb = NULL;
        png_image_free(&img);
        return -1;
    }
    *w = (int)img.width;
    *h = (int)img.height;
    return 0;
}

int img_write_ppm(const char *path, const uint8_t *rgb, int w, int h)
{
    FILE *f = fopen(path, "wb");
    int ok;
    if (!f) {
        perror(path);
        return -1;
    }
    ok = fprintf(f, "P6\n%d %d\n255\n", w, h) > 0 &&
         fwrite(rgb, 3, (size_t)w * (size_t)h, f) == (size_t)w * (size_t)h;
    if (fclose(f) != 0 || !ok) {
        fprintf(stderr, "%s: write failed\n", path);
        return -1;
    }
    return 0;
}

int y4m_write_header(FILE *f, int w, int h, int fps)
{
    if ((w & 1) || (h & 1)) {
        fprintf(stderr, "y4m: %dx%d: width and height must be even for 4:2:0\n", w, h);
        return -1;
    }
    return fprintf(f, "YUV4MPEG2 W%d H%d F%d:1 Ip A1:1 C420jpeg XCOLORRANGE=FULL\n", w, h, fps) > 0 ? 0 : -1;
}

/* Full-range BT.601 (JFIF) in integers: Y = 0.299 R + 0.587 G + 0.114 B. */
static uint8_t clamp8(int v) { return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v); }

int y4m_write_frame(FILE *f, const uint8_t *rgb, int w, int h)
{
    size_t n = (size_t)w * (size_t)h;
    uint8_t *yuv = malloc(n + n / 2);
    uint8_t *u = yuv + n, *v = u + n / 4;
    int x, y, ok;
    if (!yuv)
        return -1;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            const uint8_t *p = rgb + 3 * ((size_t)y * (size_t)w + (size_t)x);
            yuv[(size_t)y * (size_t)w + (size_t)x] = clamp8((19595 * p[0] + 38470 * p[1] + 7471 * p[2] + 32768) >> 16);
        }
    for (y = 0; y < h; y += 2)
        for (x = 0; x < w; x += 2) {
            int r = 0, g = 0, b = 0, dy, dx;
            for (dy = 0; dy < 2; dy++)
                for (dx = 0; dx < 2; dx++) {
                    const uint8_t *p = rgb + 3 * ((size_t)(y + dy) * (size_t)w + (size_t)(x + dx));
                    r += p[0];
                    g += p[1];
                    b += p[2];
                }
            /* averages of 4 samples: coefficients / 4 */
            u[(size_t)(y / 2) * (size_t)(w / 2) + (size_t)(x / 2)] =
                clamp8(128 + ((-11059 * r - 21709 * g + 32768 * b + 131072) >> 18));
            v[(size_t)(y / 2) * (size_t)(w / 2) + (size_t)(x / 2)] =
                clamp8(128 + ((32768 * r - 27439 * g - 5329 * b + 131072) >> 18));
        }
    ok = fputs("FRAME\n", f) >= 0 && fwrite(yuv, 1, n + n / 2, f) == n + n / 2;
    free(yuv);
    return ok ? 0 : -1;
}
