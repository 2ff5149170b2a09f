/* Damaged streams through the whole decoder (docs/bitstream.md §11): bit
 * errors (BER 1e-4, 1e-3, 1e-2), lost packets (1 %, 10 %, 30 %), cut
 * streams and late joining, over several seeds, on a 24-second animation
 * of octa.mbm and generic_head.mbm written here with the writer (refresh
 * points every 2 s). Each damaged stream is decoded frame by frame beside
 * the original (ports/linux/corrupt.c: packets fed at their time, 64 x 48
 * frames rendered), and the tests assert that
 *   - nothing crashes or hangs (every loop is bounded; valgrind / ASan),
 *   - nothing differs before the first damaged packet's time,
 *   - the animation state (every AU and the pose) and the picture are equal
 *     to the undamaged decoder's again by the first refresh point after the
 *     damage (after the latest event time the damaged packets carried),
 *   - a packet that fails its checks changes nothing (state checksums, and
 *     a decoder fed junk between the good packets stays equal to one that
 *     was not).
 * The recovery figures are printed. Host only. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "anim_internal.h"
#include "bs_testlib.h"
#include "corrupt.h"
#include "mbc/anim.h"
#include "mbc/decoder.h"
#include "crc32.h"

#define STREAM_S 24
#define FRAME_W 64
#define FRAME_H 48

static uint32_t rng_state;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

/* ---- a 24-second animation ----------------------------------------------------- */

/* Facial events every 40-240 ms (a random AU to a random extension, now
 * and then a FEP), a head motion every 0.4-1.6 s, in one time order. */
static tstream *make_stream(const mbc_model *m, uint32_t fps, uint32_t seed)
{
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    uint32_t tf = 0, tm = 200, end = STREAM_S * 1000;
    mbc_pose last;
    assert_non_null(s);
    mbc_bsw_default_config(&c, m);
    c.fps = (uint8_t)fps;          /* refresh points every 2 s, 100-byte packets, 1 s span */
    c.session_id = (uint16_t)seed;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    rng_state = seed * 2654435761u + 1;
    mbc_pose_identity(&last);
    while (tf < end || tm < end) {
        if (tf <= tm) {
            mbc_face_event e;
            memset(&e, 0, sizeof e);
            e.start_ms = tf;
            e.duration_ms = 40 + rnd() % 600;
            e.hold_ms = rnd() % 4 ? 0 : 300 + rnd() % 1200;
            if (m->fep_count && rnd() % 12 == 0) {
                e.kind = MBC_FACE_FEP;
                e.index = (uint16_t)(rnd() % m->fep_count);
                e.value_q16 = (mbc_q16_t)(rnd() % (101u * 65536u));
            } else {
                mbc_au_info au;
                e.kind = MBC_FACE_AU;
                e.index = (uint16_t)(rnd() % m->au_count);
                mbc_model_au(m, e.index, &au);
                e.value_q16 = (mbc_q16_t)((int32_t)au.min_pct * 65536 +
                                          (int32_t)(rnd() % (uint32_t)((au.max_pct - au.min_pct) * 65536 + 1)));
            }
            assert_int_equal(mbc_bsw_face(w, &e), MBC_OK);
            tf += 40 + rnd() % 200;
        } else {
            mbc_motion_event e;
            memset(&e, 0, sizeof e);
            e.start_ms = tm;
            e.duration_ms = 200 + rnd() % 1200;
            e.mask = 1 + rnd() % 31;
            e.from = last;
            mbc_pose_identity(&e.to);
            e.to.rot[0] = MBC_ANGLE_DEG(-12, 1) + (int32_t)(rnd() % 4370);
            e.to.rot[1] = MBC_ANGLE_DEG(-25, 1) + (int32_t)(rnd() % 9102);
            e.to.rot[2] = MBC_ANGLE_DEG(-6, 1) + (int32_t)(rnd() % 2185);
            e.to.translate_q16[0] = (int32_t)(rnd() % 13108) - 6554;
            e.to.translate_q16[1] = (int32_t)(rnd() % 13108) - 6554;
            e.to.translate_q16[2] = (int32_t)(rnd() % 26216) - 13108;
            e.to.scale_q16 = 60000 + (int32_t)(rnd() % 11000);
            last = e.to;
            assert_int_equal(mbc_bsw_motion(w, &e), MBC_OK);
            tm += 400 + rnd() % 1200;
        }
    }
    assert_int_equal(mbc_bsw_flush(w), MBC_OK);
    mbc_bsw_free(w);
    return s;
}

typedef struct fixture {
    tmodel tm;
    tstream *s;
    mbc_pkt_ref *pk;
    size_t n;
    uint32_t refreshes;
    mbc_trace trace;             /* what the undamaged decoder shows */
} fixture;

static void fixture_open(fixture *f, const char *model, uint32_t fps)
{
    size_t i;
    memset(f, 0, sizeof *f);
    assert_int_equal(tmodel_load(&f->tm, model), 0);
    f->s = make_stream(&f->tm.m, fps, 7);
    f->pk = malloc((f->s->len / MBC_BS_MIN_PACKET + 1) * sizeof *f->pk);
    assert_non_null(f->pk);
    assert_int_equal(mbc_stream_packets(f->s->buf, f->s->len, &f->tm.m, f->pk, f->s->len / MBC_BS_MIN_PACKET + 1,
                                        &f->n), 0);
    assert_int_equal((int)f->n, f->s->n);
    for (i = 0; i < f->n; i++)
        f->refreshes += f->pk[i].refresh;
    /* refresh points every 2 s or a little more (they open a packet) over 24 s */
    if (f->refreshes < STREAM_S / 3)
        printf("    %s: only %u refresh points in %zu packets\n", model, f->refreshes, f->n);
    if (getenv("TC_DUMP")) {
        char path[512];
        FILE *o;
        snprintf(path, sizeof path, "%s.%s.%u.mbc", getenv("TC_DUMP"), model, (unsigned)fps);
        o = fopen(path, "wb");
        if (o) {
            fwrite(f->s->buf, 1, f->s->len, o);
            fclose(o);
        }
    }
    assert_true(f->refreshes >= STREAM_S / 3);
    assert_int_equal(mbc_trace_stream(&f->tm.m, f->s->buf, f->s->len, FRAME_W, FRAME_H,
                                      mbc_stream_frames(f->s->buf, f->s->len, 2 * fps), &f->trace), 0);
    assert_int_equal(f->trace.accepted, f->n);
}

static void fixture_close(fixture *f)
{
    mbc_trace_free(&f->trace);
    free(f->pk);
    ts_free(f->s);
    tmodel_free(&f->tm);
}

/* ---- damage and recovery ---------------------------------------------------------- */

typedef struct tally {
    int runs, damaged_runs, recovered;
    long worst_packets, worst_frames;
    double sum_frames;
} tally;

/* Damage f's stream with p, decode it beside the original, check and print. */
static void damage_case(const fixture *f, const char *label, const mbc_corrupt_params *p, tally *t)
{
    uint8_t *out = malloc(f->s->len + 1);
    mbc_pkt_ref *pk = malloc(f->n * sizeof *pk);
    mbc_corrupt_stats st;
    mbc_recovery r;
    size_t out_len;
    assert_non_null(out);
    assert_non_null(pk);
    memcpy(pk, f->pk, f->n * sizeof *pk);
    assert_int_equal(mbc_corrupt(f->s->buf, f->s->len, pk, f->n, p, out, &out_len, &st), 0);
    assert_int_equal(mbc_compare_trace(&f->tm.m, &f->trace, out, out_len, pk, f->n, &r), 0);
    assert_int_equal(r.render_error, 0);
    assert_int_equal(r.ref_accepted, f->n);
    t->runs++;
    if (st.first_damaged < 0) {
        /* nothing hit: not a frame may differ */
        assert_int_equal(r.bad_frames, 0);
        assert_int_equal(r.accepted, f->n);
        printf("    %-14s seed %2u: no packet damaged, picture identical\n", label, (unsigned)p->seed);
        goto done;
    }
    t->damaged_runs++;
    /* the CRC caught every damaged packet (none was applied) */
    assert_true(r.accepted <= f->n - st.dropped - st.damaged - st.cut);
    /* nothing changes before the damage reaches the receiver */
    assert_true(r.first_bad < 0 || r.first_bad >= (long)pk[st.first_damaged].tick);
    if (st.cut) {
        printf("    %-14s: cut at %zu bytes (%zu packets lost); first wrong frame %ld, first lost packet at tick %u\n",
               label, st.bytes_out, st.cut, r.first_bad, pk[st.first_damaged].tick);
        goto done;
    }
    /* the first refresh point after the damage restores everything */
    assert_true(r.refresh_tick >= 0);
    if (r.recovered_frame < 0 || r.recovered_frame > r.refresh_tick)
        printf("    %-14s seed %2u: NOT recovered by the refresh point at tick %ld: last wrong frame %ld\n", label,
               (unsigned)p->seed, r.refresh_tick, r.last_bad);
    assert_true(r.recovered_frame >= 0);
    assert_true(r.recovered_frame <= r.refresh_tick);
    t->recovered++;
    if (r.packets_to_recover > t->worst_packets)
        t->worst_packets = r.packets_to_recover;
    if (r.frames_to_recover > t->worst_frames)
        t->worst_frames = r.frames_to_recover;
    t->sum_frames += (double)r.frames_to_recover;
    printf("    %-14s seed %2u: %3zu of %3zu packets hit (%zu lost, %zu bits flipped), %3u rejected, %4u bytes "
           "skipped; wrong frames %4ld..%4ld (%3u); correct again after %2ld packets (%3ld frames) at frame %4ld, "
           "refresh at %4ld\n",
           label, (unsigned)p->seed, st.dropped + st.damaged, st.packets, st.dropped, st.bits_flipped, r.rejected,
           r.skipped_bytes, r.first_bad, r.last_bad, r.bad_frames, r.packets_to_recover, r.frames_to_recover, r.recovered_frame,
           r.refresh_tick);
done:
    free(out);
    free(pk);
}

static void damage_suite(const char *model)
{
    static const double ber[3] = { 1e-4, 1e-3, 1e-2 };
    static const double drop[3] = { 1, 10, 30 };
    fixture f;
    mbc_corrupt_params p;
    int seeds = tu_under_valgrind() ? 1 : 3, i, s;
    char label[32];
    fixture_open(&f, model, 25);
    printf("    %s: %zu packets, %zu bytes, %u refresh points; damage inside bytes [%zu, %zu)\n", model, f.n,
           f.s->len, f.refreshes, f.s->len / 4, f.s->len / 2);
    for (i = 0; i < 6; i++) {
        tally t;
        memset(&t, 0, sizeof t);
        for (s = 1; s <= seeds; s++) {
            memset(&p, 0, sizeof p);
            p.truncate = -1;
            p.seed = (uint64_t)s;
            p.win_from = f.s->len / 4;
            p.win_to = f.s->len / 2;
            if (i < 3)
                p.ber = ber[i];
            else
                p.drop_pct = drop[i - 3];
            snprintf(label, sizeof label, i < 3 ? "BER %.0e" : "drop %.0f %%", i < 3 ? ber[i] : drop[i - 3]);
            damage_case(&f, label, &p, &t);
        }
        printf("    %-14s summary: %d runs, %d damaged, all recovered by the next refresh point; worst %ld packets "
               "/ %ld frames after the last damaged packet, mean %.1f frames\n",
               label, t.runs, t.damaged_runs, t.worst_packets, t.worst_frames,
               t.recovered ? t.sum_frames / t.recovered : 0.0);
    }
    /* cut streams: everything before the cut decodes as the original */
    for (s = 0; s < 3; s++) {
        tally t;
        memset(&t, 0, sizeof t);
        memset(&p, 0, sizeof p);
        p.truncate = (long)(s == 0 ? f.s->len / 3 : s == 1 ? f.s->len / 2 + 7 : f.s->len - 5);
        snprintf(label, sizeof label, "cut %ld", p.truncate);
        damage_case(&f, label, &p, &t);
        assert_int_equal(t.damaged_runs, 1);
    }
    fixture_close(&f);
}

static void test_damage_octa(void **state)
{
    (void)state;
    damage_suite("octa.mbm");
}

static void test_damage_generic_head(void **state)
{
    (void)state;
    damage_suite("generic_head.mbm");
}

/* Joining late: the first packets lost (the session header with them);
 * the picture is right from the first refresh point the receiver gets. */
static void late_join(const char *model, uint32_t fps)
{
    fixture f;
    mbc_corrupt_params p;
    tally t;
    size_t k;
    char label[32];
    fixture_open(&f, model, fps);
    memset(&t, 0, sizeof t);
    for (k = 1; k < f.n && k < 40; k += 13) {
        memset(&p, 0, sizeof p);
        p.truncate = -1;
        p.drop_pct = 100;
        p.win_to = f.pk[k].off;
        snprintf(label, sizeof label, "join %zu @%u", k, (unsigned)fps);
        damage_case(&f, label, &p, &t);
    }
    assert_true(t.damaged_runs >= 2);
    fixture_close(&f);
}

static void test_late_join(void **state)
{
    (void)state;
    late_join("octa.mbm", 25);
    late_join("generic_head.mbm", 25);
    /* a session at another frame rate than the decoder's default (25 fps):
     * the animation engine is re-initialised and its clock set to T-1 */
    late_join("generic_head.mbm", 20);
}

/* A packet that passes every check but carries an event far in the future
 * (what a CRC-16 miss on a damaged packet, or a faulty sender, produces)
 * must not block the facial queue: later events go before it (the queues
 * keep start order), so the picture recovers at the next refresh point. */
static void test_far_future_event(void **state)
{
    fixture f;
    tcraft cr;
    bs_face_q q;
    mbc_recovery r;
    mbc_pkt_ref *pk;
    uint8_t *bad;
    uint16_t seq;
    uint32_t tick;
    size_t n, o = 0;
    int k, i;
    (void)state;
    fixture_open(&f, "octa.mbm", 25);
    k = f.s->n / 3;
    while (k < f.s->n && f.pk[k].refresh)
        k++;                                     /* a packet without a session header */
    assert_true(k < f.s->n);
    assert_int_equal(mbc_bs_packet_peek(f.s->buf + f.s->off[k], f.s->plen[k], &seq, &tick), MBC_OK);
    /* packet k as a CRC miss could turn it: same number and time, one AU event 50000 ticks on */
    tc_begin(&cr, &f.tm.m, 0, tick);
    tc_type(&cr, BS_SEG_AU);
    memset(&q, 0, sizeof q);
    q.tick = tick + 50000;
    q.dur = 2;
    q.q = 70;
    assert_int_equal(bs_seg_au(&cr.io.io, &cr.coder, &cr.lim, &q), MBC_OK);
    n = tc_end(&cr, seq);
    bad = malloc(f.s->len + n);
    pk = malloc(f.n * sizeof *pk);
    assert_non_null(bad);
    assert_non_null(pk);
    memcpy(pk, f.pk, f.n * sizeof *pk);
    for (i = 0; i < f.s->n; i++) {
        const uint8_t *src = i == k ? cr.pkt : f.s->buf + f.s->off[i];
        size_t len = i == k ? n : f.s->plen[i];
        memcpy(bad + o, src, len);
        o += len;
    }
    pk[k].damage = MBC_DMG_BITS;
    assert_int_equal(mbc_compare_trace(&f.tm.m, &f.trace, bad, o, pk, f.n, &r), 0);
    printf("    forged packet %d (tick %u) accepted: %u of %u accepted; wrong frames %ld..%ld; refresh after it at %ld\n",
           k, tick, r.accepted, r.ref_accepted, r.first_bad, r.last_bad, r.refresh_tick);
    assert_true(r.refresh_tick >= 0);
    assert_true(r.recovered_frame >= 0 && r.recovered_frame <= r.refresh_tick);
    free(bad);
    free(pk);
    fixture_close(&f);
}

/* ---- a rejected packet changes nothing -------------------------------------------- */

typedef struct dec {
    void *mem;
    size_t size;
    mbc_decoder *d;
    uint8_t frame[FRAME_W * FRAME_H * 3];
} dec;

static void dec_open(dec *x, const mbc_model *m)
{
    mbc_decoder_config cfg = { FRAME_W, FRAME_H, FRAME_H, MBC_PIX_RGB888, 0, 256, 128, 0 };
    x->size = mbc_decoder_size(m, &cfg);
    assert_true(x->size > 0);
    x->mem = calloc(1, x->size);          /* every byte defined: the state is compared whole */
    assert_non_null(x->mem);
    assert_int_equal(mbc_decoder_init(&x->d, x->mem, x->size, m, &cfg), MBC_OK);
    assert_int_equal(mbc_decoder_set_output(x->d, x->frame, NULL, FRAME_W * 3, 1, NULL, NULL), MBC_OK);
}

/* CRC-32 of the core (src/crc32.c, zlib's polynomial): one implementation for all. */
static uint32_t frame_crc32(const void *p, size_t n)
{
    return mbc_crc32(0, (const uint8_t *)p, n);
}


/* Checksum of an animation engine's block (AU state, queues, pose, rest
 * mesh) but its pointers to the normal sums and the deformed positions,
 * which live in the decoder's renderer (mbc_anim_init_shared) and differ
 * between decoders. */
static uint32_t anim_sum(const mbc_anim *a, const mbc_model *m)
{
    size_t n = mbc_anim_size_shared(m, a->pos_ext != NULL);
    mbc_anim *copy = malloc(n);
    uint32_t c;
    assert_non_null(copy);
    memcpy(copy, a, n);
    copy->nacc_ext = NULL;
    copy->pos_ext = NULL;
    c = frame_crc32(copy, n);
    free(copy);
    return c;
}

/* Checksum of the decoder's animation state (anim_sum) and of its
 * statistics other than the rejection count and last error. */
static uint32_t state_sum(const dec *x, const mbc_model *m)
{
    mbc_decoder_stats st;
    uint32_t c = anim_sum(mbc_decoder_anim(x->d), m);
    mbc_decoder_get_stats(x->d, &st);
    c ^= frame_crc32(&st.packets, sizeof st.packets) * 3u;
    c ^= frame_crc32(&st.lost, sizeof st.lost) * 5u;
    c ^= frame_crc32(&st.frames, sizeof st.frames) * 7u;
    c ^= frame_crc32(&st.bytes, sizeof st.bytes) * 11u;
    c ^= frame_crc32(&st.events_dropped, sizeof st.events_dropped) * 13u;
    c ^= (uint32_t)st.has_session * 17u + (uint32_t)st.tex_pieces * 19u + mbc_decoder_fps(x->d) * 23u;
    return c;
}

/* A junk variant of packet i of s (kind 0..9) in buf; returns its length. */
static size_t junk(const tstream *s, int i, int kind, uint8_t *buf)
{
    const uint8_t *p = s->buf + s->off[i];
    size_t n = s->plen[i], k;
    memcpy(buf, p, n);
    switch (kind) {
    case 0:                                  /* one bit flipped: CRC */
        buf[rnd() % n] ^= (uint8_t)(1u << (rnd() % 8));
        return n;
    case 1:                                  /* cut short */
        return 1 + rnd() % (n - 1);
    case 2:                                  /* the previous packet again */
        if (i < 1)
            return 0;
        memcpy(buf, s->buf + s->off[i - 1], s->plen[i - 1]);
        return s->plen[i - 1];
    case 3:                                  /* an older one */
        if (i < 3)
            return 0;
        memcpy(buf, s->buf + s->off[i - 3], s->plen[i - 3]);
        return s->plen[i - 3];
    case 4:                                  /* a payload byte changed, CRC resealed */
    case 5:
        k = MBC_BS_PACKET_HEADER + (p[1] & 1 ? MBC_BS_SESSION_SIZE : 0);
        if (n < k + 3)
            return 0;
        buf[k + rnd() % (n - 2 - k)] ^= (uint8_t)(1 + rnd() % 255);
        tc_reseal(buf, n);
        return n;
    case 6:                                  /* random bytes that look like a packet */
        for (k = 0; k < n; k++)
            buf[k] = (uint8_t)rnd();
        buf[0] = 0xB1;
        buf[1] = 0;
        tc_put16(buf + 2, (uint32_t)n);
        tc_reseal(buf, n);
        return n;
    case 7:                                  /* wrong length field */
        tc_put16(buf + 2, (uint32_t)(n + 1 + rnd() % 8));
        return n;
    case 8:                                  /* a reserved flag, resealed */
        buf[1] |= 2;
        tc_reseal(buf, n);
        return n;
    default:                                 /* another model's session */
        if (!(p[1] & 1))
            return 0;
        buf[MBC_BS_PACKET_HEADER + 12] ^= 0x5A;
        tc_reseal(buf, n);
        return n;
    }
}

static void rejects_change_nothing(const char *model)
{
    tmodel tm;
    tstream *s;
    dec a, b;
    uint8_t *backup, buf[MBC_BS_MAX_PACKET + 8];
    int i, kind, codes[32], rejected = 0, accepted = 0, distinct = 0, c, next = 0;
    uint32_t f, end;
    memset(codes, 0, sizeof codes);
    assert_int_equal(tmodel_load(&tm, model), 0);
    s = make_stream(&tm.m, 25, 11);
    dec_open(&a, &tm.m);
    dec_open(&b, &tm.m);
    backup = malloc(b.size);
    assert_non_null(backup);
    rng_state = 99;
    end = 0;
    for (i = 0; i < s->n; i++) {
        uint16_t seq;
        uint32_t tick;
        assert_int_equal(mbc_bs_packet_peek(s->buf + s->off[i], s->plen[i], &seq, &tick), MBC_OK);
        end = tick > end ? tick : end;
    }
    end += 50;
    for (f = 0; f <= end; f++) {
        for (; next < s->n; next++) {
            uint16_t seq;
            uint32_t tick;
            (void)mbc_bs_packet_peek(s->buf + s->off[next], s->plen[next], &seq, &tick);
            if (tick > f)
                break;
            /* junk first, into b only */
            for (kind = 0; kind < 10; kind++) {
                size_t n = junk(s, next, kind, buf);
                uint8_t *exact;
                uint32_t before;
                int rc;
                if (!n)
                    continue;
                exact = malloc(n);
                assert_non_null(exact);
                memcpy(exact, buf, n);
                memcpy(backup, b.mem, b.size);
                before = state_sum(&b, &tm.m);
                rc = mbc_decoder_feed(b.d, exact, n);
                free(exact);
                if (rc == MBC_OK) {
                    /* a resealed mutation that decodes: undo it (the block
                     * holds pointers into itself, so restore it in place) */
                    memcpy(b.mem, backup, b.size);
                    accepted++;
                    continue;
                }
                rejected++;
                assert_true(rc < 0 && rc >= MBC_ERROR_MIN);
                if (!codes[-rc]++)
                    distinct++;
                assert_int_equal(state_sum(&b, &tm.m), before);
            }
            assert_int_equal(mbc_decoder_feed(a.d, s->buf + s->off[next], s->plen[next]), MBC_OK);
            assert_int_equal(mbc_decoder_feed(b.d, s->buf + s->off[next], s->plen[next]), MBC_OK);
        }
        if (f == 0)
            continue;
        mbc_decoder_advance(a.d);
        mbc_decoder_advance(b.d);
        /* the deformed mesh (which may live in the renderer's band memory,
         * outside anim_sum's block) until the render uses it */
        assert_memory_equal(mbc_anim_positions(mbc_decoder_anim(a.d)),
                            mbc_anim_positions(mbc_decoder_anim(b.d)), 12u * tm.m.vertex_count);
        assert_int_equal(mbc_decoder_render(a.d), MBC_OK);
        assert_int_equal(mbc_decoder_render(b.d), MBC_OK);
        assert_int_equal(anim_sum(mbc_decoder_anim(a.d), &tm.m), anim_sum(mbc_decoder_anim(b.d), &tm.m));
        assert_memory_equal(a.frame, b.frame, sizeof a.frame);
    }
    printf("    %s: %d junk packets rejected (%d distinct codes:", model, rejected, distinct);
    for (c = 0; c < 32; c++)
        if (codes[c])
            printf(" %s %d,", mbc_strerror(-c), codes[c]);
    printf(" %d resealed mutations accepted and undone); state unchanged by each, %u frames equal\n", accepted, end);
    /* CRC, truncation, duplicate, out of order, length, header, model at least */
    assert_true(distinct >= 6);
    free(backup);
    free(a.mem);
    free(b.mem);
    ts_free(s);
    tmodel_free(&tm);
}

static void test_rejected_packets_change_nothing(void **state)
{
    (void)state;
    rejects_change_nothing("octa.mbm");
    rejects_change_nothing("generic_head.mbm");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rejected_packets_change_nothing),
        cmocka_unit_test(test_damage_octa),
        cmocka_unit_test(test_damage_generic_head),
        cmocka_unit_test(test_late_join),
        cmocka_unit_test(test_far_future_event),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
