/* Small helpers shared by the Linux tools: whole files, packed models,
 * texture conversion, number parsing with range checks. Each prints a
 * message naming the file or option on error. */
#ifndef MBC_HOST_UTIL_H
#define MBC_HOST_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/model.h"

/* Whole file (or stdin for "-") into a malloc'd buffer; NULL on error. */
uint8_t *host_read_file(const char *path, size_t *len);
/* Read and load a packed model; *buf must be freed after the model's last use. */
int host_load_model(const char *path, mbc_model *m, uint8_t **buf);
/* A PNG texture as RGB565 (malloc'd); w and h must be powers of two up to max. */
uint16_t *host_load_texture565(const char *path, unsigned max_w, unsigned max_h, unsigned *w, unsigned *h);
void host_rgb888_to_565(const uint8_t *rgb, uint16_t *out, size_t n);
/* "WxH" with 2..4096 each (even, for Y4M). */
int host_parse_size(const char *s, unsigned *w, unsigned *h);
/* Decimal integer in [lo, hi]. */
int host_parse_long(const char *s, long lo, long hi, long *out);

#endif
