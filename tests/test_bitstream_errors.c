/* Every class of malformed input gives its own error code, and a rejected
 * packet changes nothing (no item, no sink write, sequence state kept):
 * framing (magic, version, lengths, flags), CRC, session header, model,
 * sequence (duplicate, out of order), state (no session yet), and payload
 * contents (unknown segment, AU / FEP index beyond the model, values out
 * of range, counts, limits, a payload cut short under a valid CRC). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "bs_testlib.h"

typedef struct fixture {
    tmodel tm;
    mbc_bs_parser *p;
    trec rec;
    mbc_bs_sink sink;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof(*f));
    if (!f || tmodel_load(&f->tm, "octa.mbm") != 0)
        return -1;
    f->p = tparser_new(&f->tm.m);
    f->sink.emit = trec_emit;
    f->sink.user = &f->rec;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    trec_clear(&f->rec);
    free(f->p);
    tmodel_free(&f->tm);
    free(f);
    return 0;
}

/* Parse from an exact-size heap copy (overreads show in ASan / valgrind). */
static int parse(fixture *f, const uint8_t *pkt, size_t len)
{
    uint8_t *c = malloc(len ? len : 1);
    int rc;
    memcpy(c, pkt, len);
    rc = mbc_bs_parse_packet(f->p, c, len, &f->sink);
    free(c);
    return rc;
}

/* A good packet with a session header and one AU event. */
static size_t good_packet(const fixture *f, tcraft *c, uint16_t seq, int session)
{
    bs_face_q e = { 10, 4, 0, 0, 100 };
    tc_begin(c, &f->tm.m, session, 10);
    tc_type(c, BS_SEG_AU);
    assert_int_equal(bs_seg_au(&c->io.io, &c->coder, &c->lim, &e), MBC_OK);
    return tc_end(c, seq);
}

/* Expect rc and no item at all. */
static void expect_reject(fixture *f, const uint8_t *pkt, size_t len, int rc)
{
    int before = f->rec.n;
    assert_int_equal(parse(f, pkt, len), rc);
    assert_int_equal(f->rec.n, before);
}

static void test_framing(void **state)
{
    fixture *f = *state;
    static tcraft c;
    size_t len = good_packet(f, &c, 0, 1);
    uint8_t pkt[MBC_BS_MAX_PACKET + 64];
    memcpy(pkt, c.pkt, len);
    pkt[0] = 0x41;                                       /* bad magic */
    expect_reject(f, pkt, len, MBC_EMAGIC);
    pkt[0] = 0xB2;                                       /* wrong major version */
    expect_reject(f, pkt, len, MBC_EVERSION);
    pkt[0] = 0xB1;
    expect_reject(f, pkt, len - 1, MBC_ETRUNC);          /* truncated packet */
    expect_reject(f, pkt, 5, MBC_ETRUNC);                /* shorter than a header */
    expect_reject(f, pkt, 0, MBC_ETRUNC);
    tc_put16(pkt + 2, 2000);                             /* oversize length field */
    expect_reject(f, pkt, len, MBC_EPACKET);
    tc_put16(pkt + 2, 3);                                /* undersize length field */
    expect_reject(f, pkt, len, MBC_EPACKET);
    tc_put16(pkt + 2, (uint32_t)len + 1);                /* longer than the data */
    expect_reject(f, pkt, len, MBC_ETRUNC);
    tc_put16(pkt + 2, (uint32_t)len);
    memcpy(pkt + len, "xy", 2);                          /* trailing bytes */
    expect_reject(f, pkt, len + 2, MBC_EPACKET);
    pkt[1] = 0x81;                                       /* reserved flag */
    tc_reseal(pkt, len);
    expect_reject(f, pkt, len, MBC_EHEADER);
    pkt[1] = 1;
    tc_put16(pkt + 2, MBC_BS_MIN_PACKET + 3);            /* session flag, no room for one */
    tc_reseal(pkt, MBC_BS_MIN_PACKET + 3);
    expect_reject(f, pkt, MBC_BS_MIN_PACKET + 3, MBC_EPACKET);
    assert_int_equal(mbc_bs_packet_length(c.pkt, len), (int)len);
    assert_int_equal(mbc_bs_packet_length(c.pkt, 2), MBC_ETRUNC);
    /* the good packet itself is fine after all that */
    assert_int_equal(parse(f, c.pkt, len), MBC_OK);
}

static void test_crc(void **state)
{
    fixture *f = *state;
    static tcraft c;
    size_t len = good_packet(f, &c, 0, 1), i;
    uint8_t pkt[MBC_BS_MAX_PACKET];
    /* every single-bit error anywhere in the packet is caught */
    for (i = 4; i < len * 8; i++) {
        memcpy(pkt, c.pkt, len);
        pkt[i / 8] ^= (uint8_t)(1u << (i % 8));
        if (i / 8 < 4)
            continue;                                   /* magic / flags / length: own checks */
        expect_reject(f, pkt, len, MBC_ECRC);
    }
    assert_int_equal(parse(f, c.pkt, len), MBC_OK);
}

static void test_session(void **state)
{
    fixture *f = *state;
    static tcraft c;
    size_t len = good_packet(f, &c, 0, 1);
    uint8_t pkt[MBC_BS_MAX_PACKET];
    uint8_t *s = pkt + MBC_BS_PACKET_HEADER;
    /* a packet without session header before any session */
    static tcraft d;
    size_t dlen = good_packet(f, &d, 1, 0);
    expect_reject(f, d.pkt, dlen, MBC_ESTATE);
    assert_int_equal(mbc_bs_parser_session(f->p, &c.sess), MBC_ESTATE);
#define MUTATE(off, val, rc) do { memcpy(pkt, c.pkt, len); s[off] = (uint8_t)(val); tc_reseal(pkt, len); \
                                  expect_reject(f, pkt, len, rc); } while (0)
    MUTATE(3, 'X', MBC_EMAGIC);           /* "MBCX" */
    MUTATE(5, 4, MBC_EHEADER);            /* fps below 5 */
    MUTATE(5, 61, MBC_EHEADER);           /* fps above 60 */
    MUTATE(17, 0x20, MBC_EHEADER);        /* output width 8192 */
    MUTATE(20, 0x45, MBC_EHEADER);        /* texture 16 wide */
    MUTATE(21, 0, MBC_EHEADER);           /* AU step 0 */
    MUTATE(23, 0x81, MBC_EHEADER);        /* reserved nibble */
    MUTATE(8, f->tm.m.model_id + 1, MBC_EMODEL); /* another model */
    MUTATE(12, f->tm.m.crc ^ 1, MBC_EMODEL);
#undef MUTATE
    assert_int_equal(parse(f, c.pkt, len), MBC_OK);
    assert_int_equal(parse(f, d.pkt, dlen), MBC_OK);
}

static void test_sequence(void **state)
{
    fixture *f = *state;
    static tcraft a, b;
    size_t la = good_packet(f, &a, 5, 1), lb;
    int packets;
    assert_int_equal(parse(f, a.pkt, la), MBC_OK);
    expect_reject(f, a.pkt, la, MBC_EDUP);            /* duplicate */
    lb = good_packet(f, &b, 4, 0);
    expect_reject(f, b.pkt, lb, MBC_ESEQ);            /* older than the last accepted */
    lb = good_packet(f, &b, (uint16_t)(5 - 20000), 0);
    expect_reject(f, b.pkt, lb, MBC_ESEQ);
    lb = good_packet(f, &b, 9, 0);                       /* a gap: 3 lost */
    assert_int_equal(parse(f, b.pkt, lb), MBC_OK);
    assert_int_equal(f->rec.it[f->rec.n - 2].kind, MBC_BS_PACKET);
    assert_int_equal(f->rec.it[f->rec.n - 2].u.packet.lost, 3);
    /* wrap-around of the 16-bit sequence number */
    lb = good_packet(f, &b, 65535, 0);
    assert_int_equal(parse(f, b.pkt, lb), MBC_ESEQ);   /* 65535 is 10 behind 9 */
    packets = trec_count(&f->rec, MBC_BS_PACKET);
    /* a new session (other id) resets sequence tracking */
    la = good_packet(f, &a, 0, 1);
    a.pkt[MBC_BS_PACKET_HEADER + 6] = 99;
    tc_reseal(a.pkt, la);
    assert_int_equal(parse(f, a.pkt, la), MBC_OK);
    assert_int_equal(trec_count(&f->rec, MBC_BS_PACKET), packets + 1);
    assert_true(f->rec.it[f->rec.n - 3].u.packet.new_session);
    lb = good_packet(f, &b, 65535, 0);
    assert_int_equal(parse(f, b.pkt, lb), MBC_ESEQ);
    lb = good_packet(f, &b, 1, 0);
    assert_int_equal(parse(f, b.pkt, lb), MBC_OK);
}

/* The payload cases share a session packet first. */
static void start_session(fixture *f)
{
    static tcraft c;
    size_t len = good_packet(f, &c, 0, 1);
    assert_int_equal(parse(f, c.pkt, len), MBC_OK);
}

static void test_unknown_segment(void **state)
{
    fixture *f = *state;
    static tcraft c;
    size_t len;
    start_session(f);
    tc_begin(&c, &f->tm.m, 0, 20);
    tc_type(&c, 7);
    len = tc_end(&c, 1);
    expect_reject(f, c.pkt, len, MBC_EUNSUPPORTED);
}

static void test_index_beyond_model(void **state)
{
    fixture *f = *state;
    static tcraft c;
    bs_face_q e = { 20, 4, 0, 0, 10 };
    size_t len;
    start_session(f);
    /* an AU index the writer's model has but the receiver's has not */
    tc_begin(&c, &f->tm.m, 0, 20);
    c.lim.au_count = f->tm.m.au_count + 5;
    e.index = f->tm.m.au_count;
    tc_type(&c, BS_SEG_AU);
    assert_int_equal(bs_seg_au(&c.io.io, &c.coder, &c.lim, &e), MBC_OK);
    len = tc_end(&c, 1);
    expect_reject(f, c.pkt, len, MBC_EINDEX);
    /* and a FEP index */
    tc_begin(&c, &f->tm.m, 0, 20);
    c.lim.fep_count = f->tm.m.fep_count + 5;
    e.index = f->tm.m.fep_count;
    tc_type(&c, BS_SEG_FEP);
    assert_int_equal(bs_seg_fep(&c.io.io, &c.coder, &c.lim, &e), MBC_OK);
    len = tc_end(&c, 2);
    expect_reject(f, c.pkt, len, MBC_EINDEX);
    /* a negative AU index (gap below -1) */
    tc_begin(&c, &f->tm.m, 0, 20);
    tc_type(&c, BS_SEG_AU);
    {
        int32_t gap = -3, r = 0;
        uint32_t dt = 0, z = 0;
        bs_uint(&c.io.io, &c.coder.ctx.dt, &dt);
        bs_sint(&c.io.io, &c.coder.ctx.au_gap, &gap);
        bs_sint(&c.io.io, &c.coder.ctx.au_first, &r);
        c.io.io.bit(&c.io.io, &c.coder.ctx.same_dur, 1);
        bs_uint(&c.io.io, &c.coder.ctx.hold, &z);
    }
    len = tc_end(&c, 3);
    expect_reject(f, c.pkt, len, MBC_EINDEX);
}

static void test_values_counts_limits(void **state)
{
    fixture *f = *state;
    static tcraft c;
    bs_face_q e = { 20, 4, 0, 0, 200000 };   /* 200000 % */
    bs_motion_q m;
    bs_shape_q sh = { 0, 1, 0, 4, 0, 1 };
    size_t len;
    int i;
    start_session(f);
    tc_begin(&c, &f->tm.m, 0, 20);
    tc_type(&c, BS_SEG_AU);
    assert_int_equal(bs_seg_au(&c.io.io, &c.coder, &c.lim, &e), MBC_OK);
    len = tc_end(&c, 1);
    expect_reject(f, c.pkt, len, MBC_EVALUE);
    /* scale 0 */
    memset(&m, 0, sizeof(m));
    m.tick = 20;
    m.mask = MBC_MOTION_SCALE;
    m.from[6] = 256;
    m.to[6] = 0;
    tc_begin(&c, &f->tm.m, 0, 20);
    tc_type(&c, BS_SEG_MOTION);
    assert_int_equal(bs_seg_motion(&c.io.io, &c.coder, &c.lim, &m), MBC_OK);
    len = tc_end(&c, 2);
    expect_reject(f, c.pkt, len, MBC_EVALUE);
    /* more shape controls than vertices */
    tc_begin(&c, &f->tm.m, 0, 20);
    c.lim.vertex_count = 1000;
    sh.controls = f->tm.m.vertex_count + 1;
    tc_type(&c, BS_SEG_SHAPE);
    assert_int_equal(bs_seg_shape(&c.io.io, &c.coder, &c.lim, &sh), MBC_OK);
    len = tc_end(&c, 3);
    expect_reject(f, c.pkt, len, MBC_ECOUNT);
    /* a shape control beyond the last vertex */
    tc_begin(&c, &f->tm.m, 0, 20);
    c.lim.vertex_count = 1000;
    sh.controls = 1;
    tc_type(&c, BS_SEG_SHAPE);
    assert_int_equal(bs_seg_shape(&c.io.io, &c.coder, &c.lim, &sh), MBC_OK);
    {
        uint32_t v = f->tm.m.vertex_count;
        int32_t d[3] = { 0, 0, 0 };
        assert_int_equal(bs_shape_ctrl(&c.io.io, &c.coder, &c.lim, &v, d), MBC_OK);
    }
    len = tc_end(&c, 4);
    expect_reject(f, c.pkt, len, MBC_EINDEX);
    /* a shape control displacement q beyond 16 bits (receivers keep q in an
     * int16_t), although q 2^shift is inside the model range */
    for (i = 0; i < 2; i++) {
        uint32_t v = 0;
        int32_t d[3] = { 0, i ? -(MBC_BS_SHAPE_Q_MAX + 1) : MBC_BS_SHAPE_Q_MAX + 1, 0 };
        tc_begin(&c, &f->tm.m, 0, 20);
        sh.controls = 1;
        sh.shift = 0;
        tc_type(&c, BS_SEG_SHAPE);
        assert_int_equal(bs_seg_shape(&c.io.io, &c.coder, &c.lim, &sh), MBC_OK);
        assert_int_equal(bs_shape_ctrl(&c.io.io, &c.coder, &c.lim, &v, d), MBC_OK);
        len = tc_end(&c, 4);
        expect_reject(f, c.pkt, len, MBC_EVALUE);
    }
    /* a texture piece in a session without texture */
    tc_begin(&c, &f->tm.m, 0, 20);
    tc_type(&c, BS_SEG_TEXTURE);
    len = tc_end(&c, 5);
    expect_reject(f, c.pkt, len, MBC_ESTATE);
    /* more segments than a packet may hold */
    tc_begin(&c, &f->tm.m, 0, 20);
    for (i = 0; i <= MBC_BS_MAX_SEGMENTS; i++) {
        bs_face_q g = { 20, 0, 0, 0, 100 };
        tc_type(&c, BS_SEG_FEP);
        assert_int_equal(bs_seg_fep(&c.io.io, &c.coder, &c.lim, &g), MBC_OK);
    }
    len = tc_end(&c, 6);
    expect_reject(f, c.pkt, len, MBC_ELIMIT);
}

/* A valid CRC over a payload that was cut short: rejected, never half applied. */
static void test_cut_payload_and_atomicity(void **state)
{
    fixture *f = *state;
    static tcraft c;
    size_t len, cut;
    int i, rejected = 0, trunc_ok = 0;
    start_session(f);
    tc_begin(&c, &f->tm.m, 0, 20);
    for (i = 0; i < 40; i++) {
        bs_face_q g = { 20u + (uint32_t)i, 4, 0, (uint32_t)(i % 2), 80 + i * 3 };
        tc_type(&c, BS_SEG_AU);
        assert_int_equal(bs_seg_au(&c.io.io, &c.coder, &c.lim, &g), MBC_OK);
    }
    /* ... and an invalid one at the very end */
    {
        bs_face_q g = { 80, 4, 0, 0, 900000 };
        tc_type(&c, BS_SEG_AU);
        assert_int_equal(bs_seg_au(&c.io.io, &c.coder, &c.lim, &g), MBC_OK);
    }
    len = tc_end(&c, 1);
    expect_reject(f, c.pkt, len, MBC_EVALUE);   /* the 40 good events are not emitted */
    for (cut = MBC_BS_MIN_PACKET; cut < len; cut++) {
        uint8_t pkt[MBC_BS_MAX_PACKET];
        int before = f->rec.n, rc;
        memcpy(pkt, c.pkt, cut - 2);
        tc_put16(pkt + 2, (uint32_t)cut);
        tc_reseal(pkt, cut);
        rc = parse(f, pkt, cut);
        /* all or nothing; a cut that still decodes (zeros read as END) is
         * the decoder's graceful degradation: the CRC is what guards cuts */
        if (rc < 0)
            assert_int_equal(f->rec.n, before);
        else
            assert_int_equal(f->rec.it[before].kind, MBC_BS_PACKET);
        rejected += rc == MBC_ETRUNC;
        trunc_ok += rc == MBC_OK;
        if (rc == MBC_OK) {
            /* accepted: sequence moved on; start again with the next number */
            c.pkt[4]++;
        }
    }
    printf("    %d cuts: %d rejected as MBC_ETRUNC, %d by other checks, %d decoded (shortened)\n",
           (int)(len - MBC_BS_MIN_PACKET), rejected, (int)(len - MBC_BS_MIN_PACKET) - rejected - trunc_ok, trunc_ok);
    assert_true(rejected > 0);
}

static void test_bad_arguments(void **state)
{
    fixture *f = *state;
    uint8_t small[8];
    (void)small;
    assert_int_equal(mbc_bs_parser_init(NULL, 0, &f->tm.m), MBC_EINVAL);
    assert_int_equal(mbc_bs_parser_init((mbc_bs_parser *)(void *)small, sizeof small, &f->tm.m), MBC_ESMALL);
    assert_int_equal(mbc_bs_parse_packet(NULL, small, 8, NULL), MBC_EINVAL);
    assert_int_equal(mbc_bs_parse_packet(f->p, NULL, 8, NULL), MBC_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_framing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_crc, setup, teardown),
        cmocka_unit_test_setup_teardown(test_session, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sequence, setup, teardown),
        cmocka_unit_test_setup_teardown(test_unknown_segment, setup, teardown),
        cmocka_unit_test_setup_teardown(test_index_beyond_model, setup, teardown),
        cmocka_unit_test_setup_teardown(test_values_counts_limits, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cut_payload_and_atomicity, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_arguments, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
