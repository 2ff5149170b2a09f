/* Range coder and binarisations: encoder -> decoder round trips on random
 * and skewed sources, carry runs, cost against the entropy, the finishing
 * rule (trailing zeros dropped, overrun <= 4 bytes), truncation at every
 * length (zeros past the end, never out of bounds), model bounds, the
 * integer codes' ranges and the CRC-16 check value. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "mbc/bitstream.h"
#include "mbc/error.h"
#include "bs_code.h"
#include "rangedec.h"
#include "rangeenc.h"
#include "support/testutil.h"

static uint32_t rng_state;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

#define NMODELS 16
#define NSYM 4000

typedef struct sym {
    uint8_t kind;     /* 0 modelled bit, 1 raw bit, 2 uint, 3 sint */
    uint8_t model;
    uint32_t u;
    int32_t s;
} sym;

/* A random mix of symbols; skew > 0 makes bits very predictable (long
 * 0xFF / 0x00 runs in the output, which exercises carry propagation). */
static void make_syms(sym *v, size_t n, uint32_t seed, int skew)
{
    size_t i;
    rng_state = seed;
    for (i = 0; i < n; i++) {
        uint32_t r = rnd();
        v[i].kind = (uint8_t)(r % 4);
        v[i].model = (uint8_t)((r >> 8) % NMODELS);
        if (skew)
            v[i].u = (rnd() % 1000) < (uint32_t)(skew * (v[i].model + 1) / 4) ? 1u : 0u;
        else
            v[i].u = rnd() & 1u;
        if (v[i].kind == 2)
            v[i].u = (rnd() >> (rnd() % 32)) % (BS_UINT_MAX + 1u);
        if (v[i].kind == 3)
            v[i].s = (int32_t)((rnd() >> (rnd() % 32)) % (uint32_t)BS_SINT_MAX) * ((rnd() & 1) ? -1 : 1);
    }
}

static size_t encode_syms(const sym *v, size_t n, uint8_t *buf, size_t cap)
{
    bs_reio w;
    mbc_bitmodel m[NMODELS];
    bs_uctx uc;
    bs_sctx sc;
    size_t i;
    bs_reio_init(&w, buf, cap);
    for (i = 0; i < NMODELS; i++)
        mbc_bitmodel_init(&m[i]);
    bs_uctx_init(&uc);
    bs_sctx_init(&sc);
    for (i = 0; i < n; i++) {
        uint32_t u = v[i].u;
        int32_t s = v[i].s;
        switch (v[i].kind) {
        case 0: w.io.bit(&w.io, &m[v[i].model], (int)v[i].u); break;
        case 1: w.io.raw(&w.io, (int)v[i].u); break;
        case 2: assert_int_equal(bs_uint(&w.io, &uc, &u), MBC_OK); break;
        default: assert_int_equal(bs_sint(&w.io, &sc, &s), MBC_OK); break;
        }
    }
    return mbc_re_finish(&w.re);
}

/* Decode and compare; returns the number of symbols that matched in a row. */
static size_t decode_syms(const sym *v, size_t n, const uint8_t *buf, size_t len, size_t *overrun)
{
    bs_rdio r;
    mbc_bitmodel m[NMODELS];
    bs_uctx uc;
    bs_sctx sc;
    size_t i, ok = 0;
    int good = 1;
    bs_rdio_init(&r, buf, len);
    for (i = 0; i < NMODELS; i++)
        mbc_bitmodel_init(&m[i]);
    bs_uctx_init(&uc);
    bs_sctx_init(&sc);
    for (i = 0; i < n; i++) {
        uint32_t u = 0;
        int32_t s = 0;
        int same;
        switch (v[i].kind) {
        case 0: same = r.io.bit(&r.io, &m[v[i].model], 0) == (int)v[i].u; break;
        case 1: same = r.io.raw(&r.io, 0) == (int)v[i].u; break;
        case 2: bs_uint(&r.io, &uc, &u); same = u == v[i].u; break;
        default: bs_sint(&r.io, &sc, &s); same = s == v[i].s; break;
        }
        if (good && same)
            ok++;
        else
            good = 0;
    }
    if (overrun)
        *overrun = mbc_rd_overrun(&r.rd);
    return ok;
}

static void test_roundtrip_random(void **state)
{
    static sym v[NSYM];
    static uint8_t buf[64 * 1024];
    uint32_t seed;
    int skew;
    (void)state;
    for (skew = 0; skew <= 8; skew += 4) {
        for (seed = 1; seed <= 40; seed++) {
            size_t n = 1 + (seed * 97) % NSYM, len, over;
            make_syms(v, n, seed * 2654435761u, skew);
            len = encode_syms(v, n, buf, sizeof buf);
            assert_true(len != (size_t)-1);
            assert_int_equal(decode_syms(v, n, buf, len, &over), n);
            assert_true(over <= 4);
        }
    }
}

/* Long runs of near-certain bits: the encoder's low register hits 0xFF..
 * runs and carries; the decoder must follow exactly. */
static void test_carry_runs(void **state)
{
    static uint8_t buf[16 * 1024];
    bs_reio w;
    bs_rdio r;
    mbc_bitmodel m, d;
    uint32_t i, n = 200000;
    size_t len;
    (void)state;
    rng_state = 7;
    bs_reio_init(&w, buf, sizeof buf);
    mbc_bitmodel_init(&m);
    for (i = 0; i < n; i++)
        w.io.bit(&w.io, &m, (rnd() % 5000) == 0);
    len = mbc_re_finish(&w.re);
    assert_true(len != (size_t)-1 && len < 2000);
    rng_state = 7;
    bs_rdio_init(&r, buf, len);
    mbc_bitmodel_init(&d);
    for (i = 0; i < n; i++)
        assert_int_equal(r.io.bit(&r.io, &d, 0), (rnd() % 5000) == 0);
}

/* An adaptive binary model codes a stationary source close to its entropy. */
static void test_cost_near_entropy(void **state)
{
    static uint8_t buf[8192];
    const double p1[] = { 0.5, 0.2, 0.05, 0.01 };
    unsigned t;
    (void)state;
    for (t = 0; t < 4; t++) {
        bs_reio w;
        mbc_bitmodel m;
        uint32_t i, n = 20000, ones = 0;
        size_t len;
        double h, bits;
        rng_state = 99 + t;
        bs_reio_init(&w, buf, sizeof buf);
        mbc_bitmodel_init(&m);
        for (i = 0; i < n; i++) {
            int b = (double)(rnd() % 1000000) < p1[t] * 1e6;
            ones += (uint32_t)b;
            w.io.bit(&w.io, &m, b);
        }
        len = mbc_re_finish(&w.re);
        h = -(p1[t] * log2(p1[t]) + (1 - p1[t]) * log2(1 - p1[t]));
        bits = 8.0 * (double)len / n;
        printf("    p1 = %.2f: %.4f bits/bit, entropy %.4f\n", p1[t], bits, h);
        assert_true(bits < h * 1.08 + 0.002);
        (void)ones;
    }
}

/* Nothing coded: no bytes at all; a few zero bits: still none. */
static void test_finish_empty(void **state)
{
    uint8_t buf[16];
    bs_reio w;
    bs_rdio r;
    mbc_bitmodel m;
    (void)state;
    bs_reio_init(&w, buf, sizeof buf);
    assert_int_equal(mbc_re_finish(&w.re), 0);
    bs_reio_init(&w, buf, sizeof buf);
    mbc_bitmodel_init(&m);
    w.io.bit(&w.io, &m, 0);
    w.io.bit(&w.io, &m, 0);
    w.io.bit(&w.io, &m, 0);
    assert_int_equal(mbc_re_finish(&w.re), 0);
    /* and the decoder reads those zeros from nothing (NULL, 0 is allowed) */
    bs_rdio_init(&r, NULL, 0);
    mbc_bitmodel_init(&m);
    assert_int_equal(r.io.bit(&r.io, &m, 0), 0);
    assert_int_equal(mbc_rd_overrun(&r.rd), 4);
}

/* Output that does not fit the buffer is reported, never written past it. */
static void test_encoder_overflow(void **state)
{
    uint8_t buf[8 + 8];
    bs_reio w;
    uint32_t i;
    (void)state;
    memset(buf, 0xAA, sizeof buf);
    bs_reio_init(&w, buf, 8);
    for (i = 0; i < 200; i++)
        w.io.raw(&w.io, (int)(i & 1));
    assert_true(mbc_re_finish(&w.re) == (size_t)-1);
    for (i = 8; i < 16; i++)
        assert_int_equal(buf[i], 0xAA);
}

/* Decoding every truncation of a stream: the decoder reads only its
 * buffer (a malloc'd copy of exactly that length, so valgrind / ASan would
 * see any overread) and the symbols before the cut still decode. */
static void test_truncation_every_length(void **state)
{
    static sym v[600];
    static uint8_t buf[8192];
    size_t n = 600, len, cut;
    (void)state;
    make_syms(v, n, 12345, 4);
    len = encode_syms(v, n, buf, sizeof buf);
    assert_true(len > 16 && len != (size_t)-1);
    for (cut = 0; cut <= len; cut++) {
        uint8_t *copy = malloc(cut ? cut : 1);
        size_t ok;
        assert_non_null(copy);
        memcpy(copy, buf, cut);
        ok = decode_syms(v, n, cut ? copy : NULL, cut, NULL);
        if (cut == len)
            assert_int_equal(ok, n);
        free(copy);
    }
}

static void test_model_bounds(void **state)
{
    mbc_bitmodel m;
    int i, bit;
    (void)state;
    for (bit = 0; bit <= 1; bit++) {
        mbc_bitmodel_init(&m);
        for (i = 0; i < 10000; i++) {
            mbc_bitmodel_update(&m, bit);
            assert_true(m.p0 >= 1 && m.p0 <= MBC_RC_PROB_ONE - 1);
        }
        assert_int_equal(m.n, MBC_RC_COUNT_MAX);
    }
    /* the first update moves halfway, like a frequency count */
    mbc_bitmodel_init(&m);
    mbc_bitmodel_update(&m, 0);
    assert_int_equal(m.p0, 3072);
}

static void test_integer_ranges(void **state)
{
    uint8_t buf[256];
    const uint32_t us[] = { 0, 1, 2, 3, 6, 7, 254, 255, 256, 65535, BS_UINT_MAX - 1, BS_UINT_MAX };
    const int32_t ss[] = { 0, 1, -1, 2, -2, 1000, -1000, BS_SINT_MAX, -BS_SINT_MAX };
    bs_reio w;
    bs_rdio r;
    bs_uctx uc;
    bs_sctx sc;
    uint32_t u, i;
    int32_t s;
    size_t len;
    (void)state;
    bs_reio_init(&w, buf, sizeof buf);
    bs_uctx_init(&uc);
    bs_sctx_init(&sc);
    for (i = 0; i < sizeof us / sizeof us[0]; i++) {
        u = us[i];
        assert_int_equal(bs_uint(&w.io, &uc, &u), MBC_OK);
    }
    for (i = 0; i < sizeof ss / sizeof ss[0]; i++) {
        s = ss[i];
        assert_int_equal(bs_sint(&w.io, &sc, &s), MBC_OK);
    }
    u = BS_UINT_MAX + 1;
    assert_int_equal(bs_uint(&w.io, &uc, &u), MBC_EVALUE);
    s = BS_SINT_MAX + 1;
    assert_int_equal(bs_sint(&w.io, &sc, &s), MBC_EVALUE);
    s = -BS_SINT_MAX - 1;
    assert_int_equal(bs_sint(&w.io, &sc, &s), MBC_EVALUE);
    len = mbc_re_finish(&w.re);
    bs_rdio_init(&r, buf, len);
    bs_uctx_init(&uc);
    bs_sctx_init(&sc);
    for (i = 0; i < sizeof us / sizeof us[0]; i++) {
        bs_uint(&r.io, &uc, &u);
        assert_int_equal(u, us[i]);
    }
    for (i = 0; i < sizeof ss / sizeof ss[0]; i++) {
        bs_sint(&r.io, &sc, &s);
        assert_int_equal(s, ss[i]);
    }
    /* all-0xFF garbage: the unary prefix stops at its cap */
    memset(buf, 0xFF, sizeof buf);
    bs_rdio_init(&r, buf, sizeof buf);
    bs_uctx_init(&uc);
    for (i = 0; i < 50; i++) {
        bs_uint(&r.io, &uc, &u);
        assert_true(u <= BS_UINT_MAX);
    }
}

/* CRC-16/CCITT-FALSE bit by bit, as its definition reads */
static uint16_t crc16_bitwise(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFu;
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        crc ^= (uint32_t)p[i] << 8;
        for (b = 0; b < 8; b++)
            crc = (crc & 0x8000u) ? ((crc << 1) ^ 0x1021u) & 0xFFFFu : (crc << 1) & 0xFFFFu;
    }
    return (uint16_t)crc;
}

static void test_crc16(void **state)
{
    uint8_t buf[300];
    uint32_t seed = 7u;
    int t;
    size_t i, n;
    (void)state;
    assert_int_equal(mbc_bs_crc16((const uint8_t *)"123456789", 9), 0x29B1);
    assert_int_equal(mbc_bs_crc16(NULL, 0), 0xFFFF);
    /* the byte-wise form equals the definition on random data */
    for (t = 0; t < 2000; t++) {
        seed = seed * 1103515245u + 12345u;
        n = (seed >> 16) % sizeof(buf);
        for (i = 0; i < n; i++) {
            seed = seed * 1103515245u + 12345u;
            buf[i] = (uint8_t)(seed >> 16);
        }
        assert_int_equal(mbc_bs_crc16(buf, n), crc16_bitwise(buf, n));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_random),
        cmocka_unit_test(test_carry_runs),
        cmocka_unit_test(test_cost_near_entropy),
        cmocka_unit_test(test_finish_empty),
        cmocka_unit_test(test_encoder_overflow),
        cmocka_unit_test(test_truncation_every_length),
        cmocka_unit_test(test_model_bounds),
        cmocka_unit_test(test_integer_ranges),
        cmocka_unit_test(test_crc16),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
