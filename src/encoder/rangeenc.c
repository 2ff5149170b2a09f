/* Adaptive binary range encoder (host only): see rangeenc.h. */
#include "rangeenc.h"

static void put_byte(mbc_re *re, uint8_t b)
{
    if (re->skip_first) {      /* the LZMA leading byte: always 0, not sent */
        re->skip_first = 0;
        return;
    }
    if (re->len < re->cap)
        re->buf[re->len] = b;
    else
        re->overflow = 1;
    re->len++;
}

/* Emit the top byte of low, resolving a pending carry through the cached
 * byte and the run of 0xFF bytes behind it (LZMA's ShiftLow). */
static void shift_low(mbc_re *re)
{
    if ((uint32_t)re->low < 0xFF000000u || (re->low >> 32) != 0) {
        uint8_t carry = (uint8_t)(re->low >> 32);
        uint8_t c = re->cache;
        do {
            put_byte(re, (uint8_t)(c + carry));
            c = 0xFF;
        } while (--re->cache_size != 0);
        re->cache = (uint8_t)(re->low >> 24);
    }
    re->cache_size++;
    re->low = (re->low & 0x00FFFFFFu) << 8;
}

static void normalise(mbc_re *re)
{
    while (re->range < MBC_RC_TOP) {
        re->range <<= 8;
        shift_low(re);
    }
}

void mbc_re_init(mbc_re *re, uint8_t *buf, size_t cap)
{
    re->buf = buf;
    re->cap = cap;
    re->len = 0;
    re->low = 0;
    re->range = 0xFFFFFFFFu;
    re->cache = 0;
    re->cache_size = 1;
    re->skip_first = 1;
    re->overflow = 0;
}

void mbc_re_bit(mbc_re *re, mbc_bitmodel *m, int bit)
{
    uint32_t bound = (re->range >> MBC_RC_PROB_BITS) * m->p0;
    if (!bit) {
        re->range = bound;
    } else {
        re->low += bound;
        re->range -= bound;
    }
    mbc_bitmodel_update(m, bit);
    normalise(re);
}

void mbc_re_raw_bit(mbc_re *re, int bit)
{
    re->range >>= 1;
    if (bit)
        re->low += re->range;
    normalise(re);
}

void mbc_re_raw(mbc_re *re, uint32_t v, unsigned n)
{
    while (n--)
        mbc_re_raw_bit(re, (int)((v >> n) & 1u));
}

size_t mbc_re_finish(mbc_re *re)
{
    uint64_t hi = re->low + re->range - 1; /* last value inside the interval */
    size_t k;
    unsigned bits;
    int i;
    /* The value in [low, hi] with the most trailing zero bits, in whole
     * bytes: the decoder supplies those zeros itself. */
    for (bits = 32; bits > 0; bits -= 8) {
        uint64_t mask = ((uint64_t)1 << bits) - 1;
        uint64_t v = (re->low + mask) & ~mask;
        if (v <= hi) {
            re->low = v;
            break;
        }
    }
    for (i = 0; i < 5; i++)
        shift_low(re);
    if (re->overflow)
        return (size_t)-1;
    /* The decoder reads exactly as many bytes as were written; dropping at
     * most 4 trailing zeros keeps its overrun within 4 bytes, the bound a
     * receiver checks (docs/bitstream.md). */
    for (k = 0; k < 4 && re->len > 0 && re->buf[re->len - 1] == 0; k++)
        re->len--;
    return re->len;
}

size_t mbc_re_finished_size(const mbc_re *re)
{
    mbc_re copy = *re;
    return mbc_re_finish(&copy);
}

static int re_bit(bs_io *io, mbc_bitmodel *m, int bit)
{
    mbc_re_bit(&((bs_reio *)(void *)io)->re, m, bit);
    return bit;
}

static int re_raw(bs_io *io, int bit)
{
    mbc_re_raw_bit(&((bs_reio *)(void *)io)->re, bit);
    return bit;
}

void bs_reio_init(bs_reio *w, uint8_t *buf, size_t cap)
{
    w->io.bit = re_bit;
    w->io.raw = re_raw;
    w->io.encoding = 1;
    mbc_re_init(&w->re, buf, cap);
}
