/* Helpers shared by the Linux tools. */
#include "host_util.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"
#include "mbc/error.h"

uint8_t *host_read_file(const char *path, size_t *len)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    uint8_t *buf = NULL;
    size_t cap = 0, n = 0;
    if (!f) {
        fprintf(stderr, "%s: %s\n", path, strerror(errno));
        return NULL;
    }
    for (;;) {
        size_t got;
        if (n == cap) {
            uint8_t *nb;
            cap = cap ? cap * 2 : 65536;
            if (cap > ((size_t)1 << 30) || !(nb = realloc(buf, cap))) {
                fprintf(stderr, "%s: too large\n", path);
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f)) {
                fprintf(stderr, "%s: read error\n", path);
                free(buf);
                buf = NULL;
            }
            break;
        }
    }
    if (f != stdin)
        fclose(f);
    *len = n;
    return buf;
}

int host_load_model(const char *path, mbc_model *m, uint8_t **buf)
{
    size_t len;
    int err;
    *buf = host_read_file(path, &len);
    if (!*buf)
        return MBC_EINVAL;
    if ((err = mbc_model_load(m, *buf, len, 0)) != MBC_OK) {
        fprintf(stderr, "%s: not a usable packed model: %s\n", path, mbc_strerror(err));
        free(*buf);
        *buf = NULL;
    }
    return err;
}

void host_rgb888_to_565(const uint8_t *rgb, uint16_t *out, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++, rgb += 3)   /* rounded, not truncated */
        out[i] = (uint16_t)((((rgb[0] * 31 + 127) / 255) << 11) | (((rgb[1] * 63 + 127) / 255) << 5) |
                            ((rgb[2] * 31 + 127) / 255));
}

uint16_t *host_load_texture565(const char *path, unsigned max_w, unsigned max_h, unsigned *w, unsigned *h)
{
    uint8_t *rgb;
    uint16_t *t;
    int iw, ih;
    if (img_read_png(path, &rgb, &iw, &ih) != 0)
        return NULL;
    if ((iw & (iw - 1)) || (ih & (ih - 1)) || (unsigned)iw > max_w || (unsigned)ih > max_h) {
        fprintf(stderr, "%s: texture %dx%d: needs powers of two up to %ux%u\n", path, iw, ih, max_w, max_h);
        free(rgb);
        return NULL;
    }
    t = malloc((size_t)iw * (size_t)ih * 2);
    if (t)
        host_rgb888_to_565(rgb, t, (size_t)iw * (size_t)ih);
    free(rgb);
    *w = (unsigned)iw;
    *h = (unsigned)ih;
    return t;
}

int host_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int host_parse_size(const char *s, unsigned *w, unsigned *h)
{
    unsigned a, b;
    char tail;
    if (sscanf(s, "%ux%u%c", &a, &b, &tail) != 2 || a < 2 || b < 2 || a > 4096 || b > 4096 || (a & 1) || (b & 1))
        return -1;
    *w = a;
    *h = b;
    return 0;
}
