/* Binarisations shared by the parser and the writer: see bs_code.h. */
#include "bs_code.h"
#include "mbc/error.h"

static int rd_bit(bs_io *io, mbc_bitmodel *m, int bit)
{
    (void)bit;
    return mbc_rd_bit(&((bs_rdio *)(void *)io)->rd, m);
}

static int rd_raw(bs_io *io, int bit)
{
    (void)bit;
    return mbc_rd_raw_bit(&((bs_rdio *)(void *)io)->rd);
}

void bs_rdio_init(bs_rdio *r, const uint8_t *buf, size_t len)
{
    r->io.bit = rd_bit;
    r->io.raw = rd_raw;
    r->io.encoding = 0;
    mbc_rd_init(&r->rd, buf, len);
}

void bs_uctx_init(bs_uctx *c)
{
    unsigned i;
    for (i = 0; i < 8; i++) {
        mbc_bitmodel_init(&c->pfx[i]);
        mbc_bitmodel_init(&c->msb[i]);
    }
}

void bs_sctx_init(bs_sctx *c)
{
    mbc_bitmodel_init(&c->nz);
    mbc_bitmodel_init(&c->sign);
    bs_uctx_init(&c->mag);
}

int bs_uint(bs_io *io, bs_uctx *c, uint32_t *v)
{
    uint32_t x = 0, k = 0, i;
    if (BS_ENCODING(io)) {
        if (*v > BS_UINT_MAX)
            return MBC_EVALUE;
        x = *v + 1;
        while ((x >> (k + 1)) != 0)
            k++;
        for (i = 0; i < k; i++)
            BS_BIT(io, &c->pfx[i < 7 ? i : 7], 1);
        if (k < BS_UINT_MAXK)
            BS_BIT(io, &c->pfx[k < 7 ? k : 7], 0);
    } else {
        while (k < BS_UINT_MAXK && BS_BIT(io, &c->pfx[k < 7 ? k : 7], 0))
            k++;
    }
    if (k > 0) {
        /* mantissa: the k bits below the leading one of v + 1 */
        uint32_t b = BS_BIT(io, &c->msb[k < 8 ? k - 1 : 7], (int)((x >> (k - 1)) & 1u));
        uint32_t m = b;
        for (i = k - 1; i-- > 0;)
            m = (m << 1) | (uint32_t)BS_RAW(io, (int)((x >> i) & 1u));
        x = (1u << k) | m;
    } else {
        x = 1;
    }
    *v = x - 1;
    return MBC_OK;
}

int bs_sint(bs_io *io, bs_sctx *c, int32_t *v)
{
    uint32_t mag = 0;
    int nz, neg = 0;
    if (BS_ENCODING(io)) {
        if (*v > BS_SINT_MAX || *v < -BS_SINT_MAX)
            return MBC_EVALUE;
        neg = *v < 0;
        mag = neg ? (uint32_t)(-*v) : (uint32_t)*v;
    }
    nz = BS_BIT(io, &c->nz, mag != 0);
    if (!nz) {
        *v = 0;
        return MBC_OK;
    }
    neg = BS_BIT(io, &c->sign, neg);
    mag -= BS_ENCODING(io) ? 1u : 0u;
    (void)bs_uint(io, &c->mag, &mag);   /* in range by construction */
    mag += 1;
    *v = neg ? -(int32_t)mag : (int32_t)mag;
    return MBC_OK;
}

void bs_rawbits(bs_io *io, uint32_t *v, unsigned n)
{
    uint32_t x = 0;
    while (n--)
        x = (x << 1) | (uint32_t)BS_RAW(io, (int)((*v >> n) & 1u));
    *v = x;
}

void bs_tree(bs_io *io, mbc_bitmodel *m, unsigned n, uint32_t *v)
{
    uint32_t node = 1, i;
    for (i = n; i-- > 0;)
        node = (node << 1) | (uint32_t)BS_BIT(io, &m[node], (int)((*v >> i) & 1u));
    *v = node - (1u << n);
}
