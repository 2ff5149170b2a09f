/* Adaptive binary range decoder: see rangedec.h and docs/bitstream.md. */
#include "rangedec.h"

/* Next input byte, or 0 past the end: the only place that touches buf. */
static uint32_t next_byte(mbc_rd *rd)
{
    uint32_t b = rd->pos < rd->len ? rd->buf[rd->pos] : 0u;
    rd->pos++;
    return b;
}

static void normalise(mbc_rd *rd)
{
    while (rd->range < MBC_RC_TOP) {
        rd->range <<= 8;
        rd->code = (rd->code << 8) | next_byte(rd);
    }
}

void mbc_rd_init(mbc_rd *rd, const uint8_t *buf, size_t len)
{
    int i;
    rd->buf = buf;
    rd->len = buf ? len : 0;
    rd->pos = 0;
    rd->range = 0xFFFFFFFFu;
    rd->code = 0;
    /* The LZMA encoder's first byte is always 0; the format drops it, so
     * the code register starts with the first 4 payload bytes. */
    for (i = 0; i < 4; i++)
        rd->code = (rd->code << 8) | next_byte(rd);
}

int mbc_rd_bit(mbc_rd *rd, mbc_bitmodel *m)
{
    uint32_t bound = (rd->range >> MBC_RC_PROB_BITS) * m->p0;
    int bit;
    if (rd->code < bound) {
        rd->range = bound;
        bit = 0;
    } else {
        /* Unsigned arithmetic: a corrupt stream can hold code >= range;
         * it then decodes ones, deterministically, without UB. */
        rd->code -= bound;
        rd->range -= bound;
        bit = 1;
    }
    mbc_bitmodel_update(m, bit);
    normalise(rd);
    return bit;
}

int mbc_rd_raw_bit(mbc_rd *rd)
{
    int bit = 0;
    rd->range >>= 1;
    if (rd->code >= rd->range) {
        rd->code -= rd->range;
        bit = 1;
    }
    normalise(rd);
    return bit;
}

uint32_t mbc_rd_raw(mbc_rd *rd, unsigned n)
{
    uint32_t v = 0;
    while (n--)
        v = (v << 1) | (uint32_t)mbc_rd_raw_bit(rd);
    return v;
}
