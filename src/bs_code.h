/* Binarisations of the bitstream (docs/bitstream.md "Coding primitives"),
 * written once for both directions: a bs_io either encodes the values it
 * is given (the host writer, src/encoder/) or decodes and returns them (the
 * receiver). The segment syntax in bs_syntax.c is therefore the same code
 * on both sides and cannot drift apart. */
#ifndef MBC_BS_CODE_H
#define MBC_BS_CODE_H

#include <stddef.h>
#include <stdint.h>
#include "rangedec.h"

typedef struct bs_io bs_io;
struct bs_io {
    /* Code one bit with model m: encoders code `bit`, decoders ignore it;
     * both return the bit coded. */
    int (*bit)(bs_io *io, mbc_bitmodel *m, int bit);
    int (*raw)(bs_io *io, int bit);  /* one bit of probability 1/2 */
    int encoding;
};

/* A receiver-only build (-DMBC_BS_DECODE_ONLY, the firmware) has no writer:
 * every coding call is the range decoder's, called directly, and the
 * encoder's branches of the shared syntax fold away. */
#if defined(MBC_BS_DECODE_ONLY)
#define BS_ENCODING(io) 0
#define BS_BIT(io, m, b) ((void)(b), mbc_rd_bit(&((bs_rdio *)(void *)(io))->rd, (m)))
#define BS_RAW(io, b) ((void)(b), mbc_rd_raw_bit(&((bs_rdio *)(void *)(io))->rd))
#else
#define BS_ENCODING(io) ((io)->encoding)
#define BS_BIT(io, m, b) ((io)->bit((io), (m), (b)))
#define BS_RAW(io, b) ((io)->raw((io), (b)))
#endif

/* The receiver's io: a range decoder. */
typedef struct bs_rdio {
    bs_io io;
    mbc_rd rd;
} bs_rdio;
void bs_rdio_init(bs_rdio *r, const uint8_t *buf, size_t len);

/* Adaptive Exp-Golomb code of an unsigned value v <= BS_UINT_MAX:
 * k = floor(log2(v + 1)) in unary (k ones, then a zero unless k = 20) with
 * one model per position (positions >= 7 share one), then the k low bits of
 * v + 1, the first with a model per k (k >= 8 share one), the rest raw. */
#define BS_UINT_MAXK 20
#define BS_UINT_MAX ((1u << (BS_UINT_MAXK + 1)) - 2u)
typedef struct bs_uctx {
    mbc_bitmodel pfx[8];
    mbc_bitmodel msb[8];
} bs_uctx;
/* Signed value: a non-zero flag, a sign flag (1 = negative), |v| - 1 as above. */
#define BS_SINT_MAX ((int32_t)BS_UINT_MAX + 1)
typedef struct bs_sctx {
    mbc_bitmodel nz, sign;
    bs_uctx mag;
} bs_sctx;

/* Models at p0 = 1/2, n = 0 (bs_coder_init sets a packet's all at once). */
void bs_uctx_init(bs_uctx *c);
void bs_sctx_init(bs_sctx *c);
/* Code *v (encoding: must be in range, else MBC_EVALUE and nothing is
 * coded; decoding: result stored). Returns MBC_OK or MBC_EVALUE. */
int bs_uint(bs_io *io, bs_uctx *c, uint32_t *v);
int bs_sint(bs_io *io, bs_sctx *c, int32_t *v);
/* n raw bits (n <= 24), most significant first. */
void bs_rawbits(bs_io *io, uint32_t *v, unsigned n);
/* n-bit symbol with a binary tree of 2^n - 1 models (m[1] is the root). */
void bs_tree(bs_io *io, mbc_bitmodel *m, unsigned n, uint32_t *v);

#endif
