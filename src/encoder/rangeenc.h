/* Adaptive binary range encoder (host only): the mirror of src/rangedec.c.
 * LZMA-style low/range/cache encoder with carry propagation; the always-0
 * first byte is not written, and finishing picks the final value with the
 * most trailing zero bytes and drops up to 4 of them (the decoder reads
 * zeros past the end). The state is plain data: a struct copy is a
 * snapshot that the writer restores when a segment does not fit. */
#ifndef MBC_RANGEENC_H
#define MBC_RANGEENC_H

#include <stddef.h>
#include <stdint.h>
#include "rangedec.h"
#include "bs_code.h"

typedef struct mbc_re {
    uint8_t *buf;
    size_t cap, len;     /* output written so far (first byte dropped) */
    uint64_t low;
    uint32_t range;
    uint8_t cache;
    uint8_t skip_first;  /* the first byte out is the LZMA leading 0 */
    uint8_t overflow;    /* output did not fit in cap */
    uint64_t cache_size;
} mbc_re;

void mbc_re_init(mbc_re *re, uint8_t *buf, size_t cap);
void mbc_re_bit(mbc_re *re, mbc_bitmodel *m, int bit);
void mbc_re_raw_bit(mbc_re *re, int bit);
void mbc_re_raw(mbc_re *re, uint32_t v, unsigned n);
/* Flush; returns the payload length, or (size_t)-1 when it did not fit. */
size_t mbc_re_finish(mbc_re *re);
/* Length mbc_re_finish() would return now (works on a copy; the bytes past
 * re->len in buf may be overwritten). */
size_t mbc_re_finished_size(const mbc_re *re);

/* The writer's bs_io: the segment syntax of bs_syntax.c encodes through it. */
typedef struct bs_reio {
    bs_io io;
    mbc_re re;
} bs_reio;
void bs_reio_init(bs_reio *w, uint8_t *buf, size_t cap);

#endif
