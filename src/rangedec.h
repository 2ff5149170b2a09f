/* Adaptive binary range decoder (docs/bitstream.md "Range coder"): the
 * LZMA-style carry-less decoder with 12-bit probabilities and a
 * count-based adaptation rate, so that models learn fast in short packets.
 * Past the end of its buffer it reads zero bytes (as Opus' ec_dec): a
 * truncated payload decodes to something, never reads out of bounds. */
#ifndef MBC_RANGEDEC_H
#define MBC_RANGEDEC_H

#include <stddef.h>
#include <stdint.h>

#define MBC_RC_PROB_BITS 12
#define MBC_RC_PROB_ONE (1u << MBC_RC_PROB_BITS)
#define MBC_RC_TOP (1u << 24)          /* renormalise below this range */
#define MBC_RC_COUNT_MAX 21            /* adaptation count saturates here */

/* Adaptive model of one binary decision: p0 = probability of a 0 bit in
 * 1/4096 (always 1..4095), n = updates seen so far (saturating). */
typedef struct mbc_bitmodel {
    uint16_t p0;
    uint16_t n;
} mbc_bitmodel;

static inline void mbc_bitmodel_init(mbc_bitmodel *m)
{
    m->p0 = MBC_RC_PROB_ONE / 2;
    m->n = 0;
}

/* Adaptation shift after n updates: about log2(n + 2), i.e. the first
 * updates move p0 like a frequency count (1/2, 1/4, ...), later ones by
 * 1/32 so that the model tracks a drifting source. */
static inline unsigned mbc_bitmodel_shift(unsigned n)
{
    return n == 0 ? 1u : n < 4 ? 2u : n < 10 ? 3u : n < 21 ? 4u : 5u;
}

static inline void mbc_bitmodel_update(mbc_bitmodel *m, int bit)
{
    unsigned s = mbc_bitmodel_shift(m->n);
    if (bit)
        m->p0 = (uint16_t)(m->p0 - (m->p0 >> s));
    else
        m->p0 = (uint16_t)(m->p0 + ((MBC_RC_PROB_ONE - m->p0) >> s));
    if (m->n < MBC_RC_COUNT_MAX)
        m->n++;
}

typedef struct mbc_rd {
    const uint8_t *buf;
    size_t len;
    size_t pos;          /* bytes consumed, may exceed len (zeros past the end) */
    uint32_t range, code;
} mbc_rd;

/* Start decoding buf[0..len) (buf may be NULL when len == 0). */
void mbc_rd_init(mbc_rd *rd, const uint8_t *buf, size_t len);
/* One bit with an adaptive model (the model is updated). */
int mbc_rd_bit(mbc_rd *rd, mbc_bitmodel *m);
/* One bit of probability 1/2 (no model). */
int mbc_rd_raw_bit(mbc_rd *rd);
/* n raw bits (0..32), most significant first. */
uint32_t mbc_rd_raw(mbc_rd *rd, unsigned n);
/* Bytes read past the end of the buffer so far. A conforming writer's
 * payload is never read more than 4 bytes past its end (docs/bitstream.md). */
static inline size_t mbc_rd_overrun(const mbc_rd *rd)
{
    return rd->pos > rd->len ? rd->pos - rd->len : 0;
}

#endif
