/* Host image files: PNG (libpng's simplified API), binary PPM, and Y4M video
 * (YUV 4:2:0, full-range BT.601, which mpv and ffplay play). RGB888 buffers,
 * row 0 at the top. Functions return 0 or -1 with a message on stderr. */
#ifndef MBC_IMAGE_IO_H
#define MBC_IMAGE_IO_H

#include <stdint.h>
#include <stdio.h>

int img_write_png(const char *path, const uint8_t *rgb, int w, int h);
/* Reads any PNG as RGB888 into a malloc'd buffer (*rgb, free() it). */
int img_read_png(const char *path, uint8_t **rgb, int *w, int *h);
int img_write_ppm(const char *path, const uint8_t *rgb, int w, int h);

/* Y4M: header once, then one frame per call; w and h must be even. */
int y4m_write_header(FILE *f, int w, int h, int fps);
int y4m_write_frame(FILE *f, const uint8_t *rgb, int w, int h);

#endif
