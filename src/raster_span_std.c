/* Textured rows for the codec's 256 x 128 texture (docs/bitstream.md, the
 * session header's default): the row filler of raster_rows.h with constant
 * shifts and masks, one copy per mode, picked by raster_span.c. Its own
 * file so that a build for size can make these fast (the firmware builds
 * this file at -O2 and the copies for other sizes at -Os). */
#define TEX_VARIANT(name, tf, of, bil, lit)                                                   \
    R_ROWS_STD(name);                                                                         \
    R_ROWS_STD(name)                                                                          \
    {                                                                                         \
        tex_rows(r, t, le, re, ra, rb, tf, of, bil, lit, 1, 1);                               \
    }
#include "raster_rows.h"
