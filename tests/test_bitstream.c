#define _POSIX_C_SOURCE 200809L  /* open_memstream, opendir */
/* Bitstream writer -> parser: round trips of events (identical up to the
 * documented quantisation), refresh points and late joining against the
 * reference animation engine, packet loss, the model update and the
 * texture pieces, golden vectors, the replay of tests/crashers and a
 * mutation smoke test. Malformed packets: test_bitstream_errors.c. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <dirent.h>
#include <cmocka.h>

#include "bs_testlib.h"
#include "mbc/decoder.h"
#include "bs_texture.h"
#include "fuzz/fuzz_harness.h"
#include "crc32.h"

static uint32_t rng_state;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

/* ---- a synthetic, tracker-like event stream ------------------------------ */
typedef struct tev {
    int motion;
    mbc_face_event f;
    mbc_motion_event m;
} tev;

/* Every `frames` frames a key instant: a few AUs move (ascending index),
 * now and then a FEP, and a head motion about once a second. */
static int gen_events(const mbc_model *m, uint32_t seed, int n, tev *out, uint32_t fps)
{
    uint32_t t = 0, frame_ms = 1000 / fps;
    int k = 0;
    mbc_pose last;
    rng_state = seed;
    mbc_pose_identity(&last);
    while (k < n) {
        uint32_t i, dur = 4 * frame_ms;
        for (i = 0; i < m->au_count && k < n; i++) {
            mbc_au_info au;
            if (rnd() % 3)
                continue;
            mbc_model_au(m, i, &au);
            memset(&out[k], 0, sizeof(out[k]));
            out[k].f.start_ms = t;
            out[k].f.duration_ms = dur;
            out[k].f.kind = MBC_FACE_AU;
            out[k].f.index = (uint16_t)i;
            out[k].f.value_q16 = (mbc_q16_t)((int32_t)au.min_pct * 65536 +
                                             (int32_t)(rnd() % (uint32_t)((au.max_pct - au.min_pct) * 65536 + 1)));
            k++;
        }
        if (m->fep_count && k < n && rnd() % 8 == 0) {
            memset(&out[k], 0, sizeof(out[k]));
            out[k].f.start_ms = t;
            out[k].f.duration_ms = 500;
            out[k].f.hold_ms = rnd() % 2 ? 0 : 200;
            out[k].f.kind = MBC_FACE_FEP;
            out[k].f.index = (uint16_t)(rnd() % m->fep_count);
            out[k].f.value_q16 = (mbc_q16_t)(rnd() % (100u * 65536u));
            k++;
        }
        if (k < n && rnd() % 6 == 0) {
            mbc_motion_event *e = &out[k].m;
            memset(&out[k], 0, sizeof(out[k]));
            out[k].motion = 1;
            e->start_ms = t;
            e->duration_ms = 1000;
            e->mask = (rnd() % 31) + 1;
            e->from = last;
            mbc_pose_identity(&e->to);
            e->to.rot[0] = MBC_ANGLE_DEG(-15, 1) + (int32_t)(rnd() % 5462);
            e->to.rot[1] = MBC_ANGLE_DEG(-30, 1) + (int32_t)(rnd() % 10923);
            e->to.rot[2] = MBC_ANGLE_DEG(-5, 1) + (int32_t)(rnd() % 1820);
            e->to.translate_q16[0] = (int32_t)(rnd() % 65536) - 32768;
            e->to.translate_q16[1] = (int32_t)(rnd() % 65536) - 32768;
            e->to.translate_q16[2] = (int32_t)(rnd() % 131072) - 65536;
            e->to.scale_q16 = 60000 + (int32_t)(rnd() % 10000);
            last = e->to;
            k++;
        }
        t += (1 + rnd() % 8) * frame_ms;
    }
    return k;
}

static int write_events(mbc_bsw *w, const tev *ev, int n)
{
    int i, rc;
    for (i = 0; i < n; i++) {
        rc = ev[i].motion ? mbc_bsw_motion(w, &ev[i].m) : mbc_bsw_face(w, &ev[i].f);
        if (rc != MBC_OK) {
            printf("    event %d (%s) rejected: %s\n", i, ev[i].motion ? "motion" : "face", mbc_strerror(rc));
            return rc;
        }
    }
    return mbc_bsw_flush(w);
}

static uint32_t requant_ms(uint32_t ms, uint32_t fps)
{
    return bs_ticks_to_ms(bs_ms_to_ticks(ms, fps), fps);
}

static int32_t iabs32(int32_t v) { return v < 0 ? -v : v; }

/* Parsed events equal the input up to the documented quantisation. */
static void check_events(const mbc_model *m, const mbc_bsw_config *c, const tev *ev, int n, const trec *r)
{
    int i, k = 0;
    int32_t step = (int32_t)c->au_step_q4 * 4096;
    for (i = 0; i < r->n; i++) {
        const mbc_bs_item *it = &r->it[i];
        if (it->kind != MBC_BS_FACE && it->kind != MBC_BS_MOTION)
            continue;
        assert_true(k < n);
        assert_int_equal(it->kind == MBC_BS_MOTION, ev[k].motion);
        if (!ev[k].motion) {
            const mbc_face_event *a = &ev[k].f, *b = &it->u.face;
            mbc_q16_t want = a->value_q16;
            assert_int_equal(b->start_ms, requant_ms(a->start_ms, c->fps));
            assert_int_equal(b->duration_ms, requant_ms(a->duration_ms, c->fps));
            assert_int_equal(b->hold_ms, requant_ms(a->hold_ms, c->fps));
            assert_int_equal(b->kind, a->kind);
            assert_int_equal(b->index, a->index);
            if (a->kind == MBC_FACE_AU) {
                mbc_au_info au;
                mbc_model_au(m, a->index, &au);
                want = mbc_clamp32(want, au.min_pct * 65536, au.max_pct * 65536);
            } else {
                want = mbc_clamp32(want, 0, 100 * 65536);
                assert_true(b->value_q16 >= 0 && b->value_q16 <= 100 * 65536);
            }
            assert_true(iabs32(b->value_q16 - want) <= step / 2);
        } else {
            const mbc_motion_event *a = &ev[k].m, *b = &it->u.motion;
            unsigned ch;
            assert_int_equal(b->start_ms, requant_ms(a->start_ms, c->fps));
            assert_int_equal(b->duration_ms, requant_ms(a->duration_ms, c->fps));
            assert_int_equal(b->mask, a->mask);
            for (ch = 0; ch < BS_CHANNELS; ch++) {
                unsigned g = bs_channel_group(ch);
                int32_t half = (int32_t)1 << ((g == 0 ? c->rot_shift : g == 1 ? c->trans_shift : c->scale_shift) - 1);
                if (!(a->mask & bs_channel_bit(ch))) {
                    assert_int_equal(bs_pose_get(&b->from, ch), ch == 6 ? 65536 : 0);
                    continue;
                }
                assert_true(iabs32(bs_pose_get(&b->from, ch) - bs_pose_get(&a->from, ch)) <= half);
                assert_true(iabs32(bs_pose_get(&b->to, ch) - bs_pose_get(&a->to, ch)) <= half);
            }
        }
        k++;
    }
    assert_int_equal(k, n);
}

/* Write n synthetic events, parse every packet, compare. */
static void roundtrip(const tmodel *tm, uint32_t max_packet, uint8_t au_step, int n, uint32_t seed)
{
    tev *ev = calloc((size_t)n, sizeof(*ev));
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bs_parser *p = tparser_new(&tm->m);
    mbc_bs_sink sink;
    trec r;
    int i;
    memset(&r, 0, sizeof(r));
    assert_non_null(ev);
    n = gen_events(&tm->m, seed, n, ev, 25);
    mbc_bsw_default_config(&c, &tm->m);
    c.max_packet = max_packet;
    c.au_step_q4 = au_step;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    memset(&sink, 0, sizeof(sink));
    sink.emit = trec_emit;
    sink.user = &r;
    for (i = 0; i < s->n; i++) {
        assert_true(s->plen[i] <= max_packet);
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
    }
    check_events(&tm->m, &c, ev, n, &r);
    assert_int_equal(trec_count(&r, MBC_BS_PACKET), s->n);
    trec_clear(&r);
    mbc_bsw_free(w);
    ts_free(s);
    free(p);
    free(ev);
}

static void test_roundtrip_octa(void **state)
{
    tmodel tm;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    roundtrip(&tm, 50, 16, 400, 1);
    roundtrip(&tm, 100, 16, 400, 2);
    roundtrip(&tm, 1024, 4, 400, 3);
    roundtrip(&tm, 64, 80, 300, 4);
    tmodel_free(&tm);
}

static void test_roundtrip_generic_head(void **state)
{
    tmodel tm;
    (void)state;
    if (tmodel_load(&tm, "generic_head.mbm") != 0) {
        printf("    generic_head.mbm absent: skipped\n");
        skip();
    }
    roundtrip(&tm, 50, 16, 1500, 11);
    roundtrip(&tm, 200, 32, 1500, 12);
    tmodel_free(&tm);
}

/* ---- refresh points, late joining, loss ------------------------------------ */

/* A receiver that applies the events to the reference animation engine,
 * feeding each packet of tick T after frame T - 1 (docs/bitstream.md §4). */
typedef struct rx {
    const mbc_model *m;
    mbc_anim *anim;
    int refreshes, checked, au_step_q16, moving_aus, moving_channels, refresh_aus;
    int32_t max_err, max_pose_err;
    int32_t pose_step[7];
    uint32_t timing_errors;      /* finish frames, busy time, rest flag that differ */
} rx;

static void rx_step_to_packet(rx *x, uint32_t tick)
{
    while (mbc_anim_frame(x->anim) + 1u < tick)
        mbc_anim_step(x->anim);
}

static void rx_emit(void *user, const mbc_bs_item *it)
{
    rx *x = user;
    uint32_t i;
    if (it->kind == MBC_BS_PACKET)
        rx_step_to_packet(x, it->tick);
    else if (it->kind == MBC_BS_FACE)
        assert_int_equal(mbc_anim_push_face(x->anim, &it->u.face), MBC_OK);
    else if (it->kind == MBC_BS_MOTION)
        assert_int_equal(mbc_anim_push_motion(x->anim, &it->u.motion), MBC_OK);
    else if (it->kind == MBC_BS_REFRESH) {
        /* the refresh carries, quantised, the state this receiver has */
        const mbc_anim_state *r = &it->u.refresh.state;
        mbc_anim_state own;
        x->refreshes++;
        mbc_anim_get_state(x->anim, &own);
        for (i = it->u.refresh.au_first; i < (uint32_t)it->u.refresh.au_first + it->u.refresh.au_n; i++) {
            int32_t e = iabs32(r->au_q16[i] - own.au_q16[i]);
            int32_t ed = iabs32(r->au_dst_q16[i] - own.au_dst_q16[i]);
            x->max_err = e > x->max_err ? e : x->max_err;
            x->max_err = ed > x->max_err ? ed : x->max_err;
            x->timing_errors += r->au_finish[i] != own.au_finish[i];
            x->moving_aus += own.au_finish[i] > mbc_anim_frame(x->anim);
        }
        x->refresh_aus += it->u.refresh.au_n;
        for (i = 0; i < 7 && it->u.refresh.has_pose; i++) {
            int32_t e = iabs32(bs_pose_get(&r->pose, i) - bs_pose_get(&own.pose, i));
            int32_t et = iabs32(bs_pose_get(&r->pose_to, i) - bs_pose_get(&own.pose_to, i));
            assert_true(2 * e <= x->pose_step[i] && 2 * et <= x->pose_step[i]);
            x->timing_errors += r->pose_finish[i] != own.pose_finish[i];
            x->moving_channels += own.pose_finish[i] > mbc_anim_frame(x->anim);
        }
        if (it->u.refresh.has_pose) {
            x->timing_errors += r->face_busy_until != own.face_busy_until;
            x->timing_errors += r->resting != own.resting;
            x->checked++;
        }
        assert_int_equal(mbc_anim_set_state(x->anim, r, it->u.refresh.au_first, it->u.refresh.au_n,
                                            it->u.refresh.has_pose), MBC_OK);
    }
}

static void test_refresh_and_late_join(void **state)
{
    tmodel tm;
    tev *ev = calloc(600, sizeof(*ev));
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bs_parser *p;
    mbc_bs_sink sink;
    rx x;
    trec r;
    size_t asize;
    int n, i, first_ok = -1, refreshes;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    n = gen_events(&tm.m, 77, 600, ev, 25);
    mbc_bsw_default_config(&c, &tm.m);
    c.max_packet = 60;
    c.refresh_ms = 1000;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    /* a receiver from the start: its animation state matches every refresh */
    memset(&x, 0, sizeof(x));
    asize = mbc_anim_size(tm.m.vertex_count, tm.m.triangle_count);
    x.anim = malloc(asize);
    assert_int_equal(mbc_anim_init(x.anim, asize, &tm.m, 25), MBC_OK);
    for (i = 0; i < 7; i++)
        x.pose_step[i] = 1 << (i < 3 ? c.rot_shift : i < 6 ? c.trans_shift : c.scale_shift);
    p = tparser_new(&tm.m);
    memset(&sink, 0, sizeof(sink));
    sink.emit = rx_emit;
    sink.user = &x;
    for (i = 0; i < s->n; i++)
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
    printf("    %d packets, %d refresh points in %d parts, %d AUs and %d motion channels moving there, "
           "max AU error %.3f %%\n", s->n, x.checked, x.refreshes, x.moving_aus, x.moving_channels,
           x.max_err / 65536.0);
    /* every refresh point carried every AU, in one part or several */
    assert_true(x.checked >= 5 && x.refresh_aus == x.checked * (int)tm.m.au_count);
    /* values within half a quantisation step, times exact; running
     * transitions were carried (the streams have some at refresh points) */
    assert_true(x.max_err <= c.au_step_q4 * 4096 / 2 + 1);
    assert_int_equal(x.timing_errors, 0);
    assert_true(x.moving_aus > 0 && x.moving_channels > 0);
    /* a receiver joining in the middle: nothing until a session header, then a refresh */
    free(p);
    p = tparser_new(&tm.m);
    memset(&r, 0, sizeof(r));
    sink.emit = trec_emit;
    sink.user = &r;
    for (i = s->n / 2; i < s->n; i++) {
        int rc = tparse(p, s, i, &sink);
        if (first_ok < 0 && rc == MBC_ESTATE)
            continue;
        assert_int_equal(rc, MBC_OK);
        if (first_ok < 0)
            first_ok = i;
    }
    assert_true(first_ok >= s->n / 2);
    assert_int_equal(r.it[0].kind, MBC_BS_PACKET);
    assert_true(r.it[0].u.packet.has_session && r.it[0].u.packet.new_session);
    refreshes = trec_count(&r, MBC_BS_REFRESH);
    assert_true(refreshes >= 1);
    trec_clear(&r);
    mbc_bsw_free(w);
    free(x.anim);
    free(p);
    ts_free(s);
    free(ev);
    tmodel_free(&tm);
}

/* ---- a sender that restarts with the same session header ---------------------------- */

typedef struct dec_run {
    void *mem;
    mbc_decoder *d;
    int next;
} dec_run;

static void dec_run_open(dec_run *r, const mbc_model *m)
{
    mbc_decoder_config cfg = { 32, 24, 24, MBC_PIX_RGB565, 0, 0, 0, 0 };
    size_t size = mbc_decoder_size(m, &cfg);
    r->mem = malloc(size);
    r->next = 0;
    assert_non_null(r->mem);
    assert_int_equal(mbc_decoder_init(&r->d, r->mem, size, m, &cfg), MBC_OK);
}

/* Feed the packets of s due at frame f (tick <= f), then compute frame f. */
static void dec_run_frame(dec_run *r, const tstream *s, uint32_t f)
{
    for (; r->next < s->n; r->next++) {
        uint16_t seq;
        uint32_t tick;
        assert_int_equal(mbc_bs_packet_peek(s->buf + s->off[r->next], s->plen[r->next], &seq, &tick), MBC_OK);
        if (tick > f)
            break;
        assert_int_equal(mbc_decoder_feed(r->d, s->buf + s->off[r->next], s->plen[r->next]), MBC_OK);
    }
    if (f > 0)
        mbc_decoder_advance(r->d);
}

static int same_anim(const mbc_model *m, mbc_decoder *a, mbc_decoder *b)
{
    mbc_pose pa, pb;
    uint32_t i;
    for (i = 0; i < m->au_count; i++)
        if (mbc_anim_au_extension(mbc_decoder_anim(a), i) != mbc_anim_au_extension(mbc_decoder_anim(b), i))
            return 0;
    mbc_anim_pose(mbc_decoder_anim(a), &pa);
    mbc_anim_pose(mbc_decoder_anim(b), &pb);
    return memcmp(&pa, &pb, sizeof pa) == 0 && mbc_anim_frame(mbc_decoder_anim(a)) ==
                                                  mbc_anim_frame(mbc_decoder_anim(b));
}

/* The same stream sent twice (a sender restarted with the same session
 * header, its numbers from 0 again): the receiver takes the second run as a
 * new session and shows exactly what a receiver that saw only it shows. */
static void test_sender_restart(void **state)
{
    tmodel tm;
    tev *ev = calloc(300, sizeof(*ev));
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    dec_run a, b;
    uint32_t f, frames;
    uint16_t seq;
    mbc_decoder_stats st;
    int n;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    n = gen_events(&tm.m, 5, 300, ev, 25);
    mbc_bsw_default_config(&c, &tm.m);
    c.max_packet = 50;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    mbc_bsw_free(w);
    assert_true(s->n > MBC_BS_RESTART_GAP + 1);
    assert_int_equal(mbc_bs_packet_peek(s->buf + s->off[s->n - 1], s->plen[s->n - 1], &seq, &frames), MBC_OK);
    frames += 30;
    dec_run_open(&a, &tm.m);
    dec_run_open(&b, &tm.m);
    for (f = 0; f <= frames; f++)
        dec_run_frame(&a, s, f);
    /* the restart */
    a.next = 0;
    for (f = 0; f <= frames; f++) {
        dec_run_frame(&a, s, f);
        dec_run_frame(&b, s, f);
        assert_true(same_anim(&tm.m, a.d, b.d));
    }
    mbc_decoder_get_stats(a.d, &st);
    assert_int_equal(st.packets, 2u * (uint32_t)s->n);
    assert_int_equal(st.rejected, 0);
    /* an old packet taken for a restart (a duplicate delivered very late):
     * the receiver starts over, and is right again from the next refresh
     * point, whose header puts its clock back on the stream's */
    {
        dec_run x;
        int old = 0, k, last_key = 0;
        uint16_t s0;
        uint32_t t0;
        for (k = 0; k < s->n; k++)
            if (s->buf[s->off[k] + 1] & 0x01u)
                last_key = k;
        dec_run_open(&x, &tm.m);
        free(b.mem);
        dec_run_open(&b, &tm.m);
        assert_int_equal(mbc_bs_packet_peek(s->buf + s->off[last_key], s->plen[last_key], &s0, &t0), MBC_OK);
        for (f = 0; f <= frames; f++) {
            if (!old && x.next > MBC_BS_RESTART_GAP + 2 && x.next < last_key - 1) {
                /* packet 0 (session header, number 0) arrives again */
                assert_int_equal(mbc_decoder_feed(x.d, s->buf + s->off[0], s->plen[0]), MBC_OK);
                old = 1;
            }
            dec_run_frame(&x, s, f);
            dec_run_frame(&b, s, f);
            if (f > t0 + 2)
                assert_true(same_anim(&tm.m, b.d, x.d));
        }
        assert_true(old);
        free(x.mem);
    }
    /* a packet with the session header only a little behind is late, not a restart */
    for (n = s->n - 2; n > 0 && !(s->buf[s->off[n] + 1] & 0x01u); n--)
        ;
    assert_true(n > 0 && n >= s->n - 1 - MBC_BS_RESTART_GAP);
    assert_int_equal(mbc_decoder_feed(a.d, s->buf + s->off[n], s->plen[n]), MBC_ESEQ);
    free(a.mem);
    free(b.mem);
    ts_free(s);
    free(ev);
    tmodel_free(&tm);
}

/* ---- a frame in progress while the mesh changes ------------------------------------- */

#define MF_W 64
#define MF_H 48
typedef struct mf_dec {
    void *mem;
    mbc_decoder *d;
    uint16_t frame[MF_W * MF_H];
} mf_dec;

static void mf_open(mf_dec *x, const mbc_model *m, unsigned band_lines)
{
    mbc_decoder_config cfg = { MF_W, MF_H, band_lines, MBC_PIX_RGB565, 0, 0, 0, 0 };
    size_t size = mbc_decoder_size(m, &cfg);
    x->mem = malloc(size);
    assert_non_null(x->mem);
    assert_int_equal(mbc_decoder_init(&x->d, x->mem, size, m, &cfg), MBC_OK);
    /* a whole-frame buffer drawn band by band */
    assert_int_equal(mbc_decoder_set_output(x->d, x->frame, NULL, MF_W * 2, 1, NULL, NULL), MBC_OK);
}

static void mf_feed(mf_dec *x, const tstream *s, int from, int to)
{
    int i;
    for (i = from; i < to; i++)
        assert_int_equal(mbc_decoder_feed(x->d, s->buf + s->off[i], s->plen[i]), MBC_OK);
}

/* The animation engine deforms into the renderer's vertex cache (its
 * normal sums) and its band memory (its positions; the band memory is made
 * that big where a band's z-buffer and set-up cache are smaller), so the
 * decoder never deforms under a frame in progress: a
 * model update completed between the bands, or an advance, ends the frame
 * (the next render is whole and right), and rendering the same state again
 * gives the same picture. */
static void check_mesh_changes(unsigned band_lines)
{
    tmodel tm;
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_face_event e;
    mf_dec a, b, cc;
    mbc_render *r;
    uint16_t *vert;
    mbc_q16_t (*disp)[3];
    uint32_t v, n = 0, k;
    if (tmodel_load(&tm, "generic_head.mbm") != 0) {
        printf("    generic_head.mbm absent: skipped\n");
        skip();
    }
    vert = malloc(tm.m.vertex_count * sizeof(*vert));
    disp = malloc(tm.m.vertex_count * sizeof(*disp));
    assert_true(vert && disp);
    for (v = 0; v < tm.m.vertex_count; v += 5, n++) {
        vert[n] = (uint16_t)v;
        for (k = 0; k < 3; k++)
            disp[n][k] = (mbc_q16_t)(k == 0 ? 9000 : 3000);   /* the head widened, shifted */
    }
    mbc_bsw_default_config(&c, &tm.m);
    c.carousel = 0;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    memset(&e, 0, sizeof e);
    e.kind = MBC_FACE_AU;
    e.index = 0;
    e.value_q16 = 40 * 65536;
    assert_int_equal(mbc_bsw_face(w, &e), MBC_OK);
    assert_int_equal(mbc_bsw_flush(w), MBC_OK);               /* packet 0: session + the AU */
    assert_int_equal(s->n, 1);
    assert_int_equal(mbc_bsw_set_shape(w, vert, (const mbc_q16_t(*)[3])disp, n, 4, 4), MBC_OK);
    assert_true(mbc_bsw_send_pieces(w, 0, 1000) > 0);         /* packets 1..: the model update */
    mbc_bsw_free(w);
    mf_open(&a, &tm.m, band_lines);
    mf_open(&b, &tm.m, band_lines);
    mf_open(&cc, &tm.m, band_lines);
    {
        /* where the deformed mesh lives: the renderer's band memory or the engine */
        size_t bytes;
        const uint8_t *bm = mbc_render_band_memory(mbc_decoder_renderer(a.d), &bytes);
        const uint8_t *pos = (const uint8_t *)(const void *)mbc_anim_positions(mbc_decoder_anim(a.d));
        assert_true(pos >= bm && pos + 12u * tm.m.vertex_count <= bm + bytes);
    }
    mf_feed(&a, s, 0, 1);
    mf_feed(&b, s, 0, 1);
    mf_feed(&cc, s, 0, s->n);
    /* frame 1 of a: the update completes after two bands and ends the frame */
    mbc_decoder_advance(a.d);
    r = mbc_decoder_renderer(a.d);
    assert_int_equal(mbc_decoder_render_begin(a.d), MBC_OK);
    assert_int_equal(mbc_render_band(r), MBC_OK);
    assert_int_equal(mbc_render_band(r), MBC_OK);
    mf_feed(&a, s, 1, s->n);
    assert_int_equal(mbc_render_band(r), MBC_RENDER_DONE);
    /* frame 1 rendered again has it, as c's (fed everything up front) */
    assert_int_equal(mbc_decoder_render(a.d), MBC_OK);
    mbc_decoder_advance(cc.d);
    assert_int_equal(mbc_decoder_render(cc.d), MBC_OK);
    assert_memory_equal(a.frame, cc.frame, sizeof a.frame);
    mbc_decoder_advance(b.d);                                   /* b never saw the update */
    assert_int_equal(mbc_decoder_render(b.d), MBC_OK);
    assert_true(memcmp(a.frame, b.frame, sizeof a.frame) != 0);
    /* frame 2 */
    mbc_decoder_advance(a.d);
    assert_int_equal(mbc_decoder_render(a.d), MBC_OK);
    mbc_decoder_advance(cc.d);
    assert_int_equal(mbc_decoder_render(cc.d), MBC_OK);
    assert_memory_equal(a.frame, cc.frame, sizeof a.frame);
    /* the same state rendered again: the same picture (the normals the
     * first render projected over are computed again) */
    memset(a.frame, 0, sizeof a.frame);
    assert_int_equal(mbc_decoder_render(a.d), MBC_OK);
    assert_memory_equal(a.frame, cc.frame, sizeof a.frame);
    /* an advance during the bands ends the frame; the next one is whole */
    assert_int_equal(mbc_decoder_render_begin(a.d), MBC_OK);
    assert_int_equal(mbc_render_band(r), MBC_OK);
    mbc_decoder_advance(a.d);
    assert_int_equal(mbc_render_band(r), MBC_RENDER_DONE);
    assert_int_equal(mbc_decoder_render(a.d), MBC_OK);
    mbc_decoder_advance(cc.d);
    assert_int_equal(mbc_decoder_render(cc.d), MBC_OK);
    assert_memory_equal(a.frame, cc.frame, sizeof a.frame);
    free(a.mem);
    free(b.mem);
    free(cc.mem);
    free(vert);
    free(disp);
    ts_free(s);
    tmodel_free(&tm);
}

static void test_mesh_changes_during_a_frame(void **state)
{
    (void)state;
    /* 64-pixel rows: 8 lines of z-buffer and the set-up cache (1 KB + 32 entries of
     * about 100 bytes) hold less than the head's 476 positions (5.6 KB), 32 lines more */
    assert_true(mbc_render_band_memory_size(64, 8) < 476u * 12u);
    assert_true(mbc_render_band_memory_size(64, 32) >= 476u * 12u);
    check_mesh_changes(8);
    check_mesh_changes(32);
}

/* Dropped packets: every later packet still decodes, reports the gap, and
 * gives exactly the events it gave the lossless receiver. */
static void test_loss(void **state)
{
    tmodel tm;
    tev *ev = calloc(500, sizeof(*ev));
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bs_parser *p;
    mbc_bs_sink sink;
    trec all, lossy;
    int n, i, j, a = 0, b = 0, dropped = 0;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    n = gen_events(&tm.m, 5, 500, ev, 25);
    mbc_bsw_default_config(&c, &tm.m);
    c.max_packet = 50;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    memset(&all, 0, sizeof(all));
    memset(&lossy, 0, sizeof(lossy));
    memset(&sink, 0, sizeof(sink));
    sink.emit = trec_emit;
    p = tparser_new(&tm.m);
    sink.user = &all;
    for (i = 0; i < s->n; i++)
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
    free(p);
    p = tparser_new(&tm.m);
    sink.user = &lossy;
    for (i = 0; i < s->n; i++) {
        /* keep packet 0 (the session); then lose bursts of 1-3 packets */
        if (i > 0 && (i % 7 == 3 || i % 7 == 4 || i % 11 == 5)) {
            dropped++;
            continue;
        }
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
    }
    /* walk both records packet by packet */
    for (i = 0; i < s->n; i++) {
        int lost_here = i > 0 && (i % 7 == 3 || i % 7 == 4 || i % 11 == 5);
        assert_int_equal(all.it[a].kind, MBC_BS_PACKET);
        if (lost_here) {
            for (a++; a < all.n && all.it[a].kind != MBC_BS_PACKET; a++)
                ;
            continue;
        }
        assert_int_equal(lossy.it[b].kind, MBC_BS_PACKET);
        assert_int_equal(lossy.it[b].u.packet.seq, all.it[a].u.packet.seq);
        for (a++, b++; a < all.n && all.it[a].kind != MBC_BS_PACKET; a++, b++) {
            assert_true(b < lossy.n);
            assert_int_equal(lossy.it[b].kind, all.it[a].kind);
            assert_memory_equal(&lossy.it[b], &all.it[a], sizeof(mbc_bs_item));
        }
    }
    assert_int_equal(b, lossy.n);
    for (i = s->n - 1; i > 0 && (i % 7 == 3 || i % 7 == 4 || i % 11 == 5); i--)
        dropped--;               /* losses at the very end show in no later packet */
    for (i = 0, j = 0; i < lossy.n; i++)
        if (lossy.it[i].kind == MBC_BS_PACKET)
            j += lossy.it[i].u.packet.lost;
    assert_int_equal(j, dropped);
    trec_clear(&all);
    trec_clear(&lossy);
    mbc_bsw_free(w);
    free(p);
    ts_free(s);
    free(ev);
    tmodel_free(&tm);
}

/* ---- model update ------------------------------------------------------------ */

/* A model update of controls every `stride` vertices, displacements up to
 * +-amp Q16 quantised by 2^shift, through writer and parser: the receiver
 * holds the coded values and builds the sender's mesh exactly. */
static void shape_case(const tmodel *tm, uint32_t max_packet, uint32_t stride, uint32_t iterations,
                       uint32_t shift, int32_t amp)
{
    const mbc_model *m = &tm->m;
    uint32_t nv = m->vertex_count, n = 0, v, k;
    uint16_t *vert = malloc(nv * sizeof(*vert));
    mbc_q16_t (*disp)[3] = malloc(nv * sizeof(*disp));
    int16_t *ctrl = calloc(3u * nv, sizeof(*ctrl));
    mbc_q16_t *out = calloc(3u * nv, sizeof(*out)), *ref = calloc(3u * nv, sizeof(*ref));
    uint8_t *mask = calloc((nv + 7) / 8, 1), *mask_ref = calloc((nv + 7) / 8, 1);
    uint8_t *sh = calloc((nv + 1) / 2, 1), *sh_ref = calloc((nv + 1) / 2, 1);
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bs_parser *p = tparser_new(m);
    mbc_bs_sink sink;
    trec r;
    int i, pieces = 0;
    rng_state = 321 + stride;
    for (v = 0; v < nv; v += stride) {
        vert[n] = (uint16_t)v;
        for (k = 0; k < 3; k++)
            disp[n][k] = (int32_t)(rnd() % (2u * (uint32_t)amp + 1u)) - amp;
        /* what the receiver must end up with: the coded value and its shift */
        for (k = 0; k < 3; k++)
            ctrl[3 * v + k] = (int16_t)bs_round_div(disp[n][k], 1 << shift);
        sh_ref[v >> 1] = (uint8_t)(sh_ref[v >> 1] | (shift << (4 * (v & 1))));
        mask_ref[v >> 3] = (uint8_t)(mask_ref[v >> 3] | (1u << (v & 7)));
        n++;
    }
    assert_int_equal(mbc_bs_shape_build(m, ctrl, sh_ref, mask_ref, iterations, ref), MBC_OK);
    memset(ctrl, 0x55, 3u * nv * sizeof(*ctrl));
    memset(sh, 0xAA, (nv + 1) / 2);
    mbc_bsw_default_config(&c, m);
    c.max_packet = max_packet;
    c.carousel = 0;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_int_equal(mbc_bsw_set_shape(w, vert, (const mbc_q16_t(*)[3])disp, n, iterations, shift), MBC_OK);
    assert_true(mbc_bsw_send_pieces(w, 0, 1000) > 0);
    assert_int_equal(mbc_bsw_pieces_pending(w), 0);
    memset(&r, 0, sizeof(r));
    memset(&sink, 0, sizeof(sink));
    sink.emit = trec_emit;
    sink.user = &r;
    sink.shape_ctrl_q = ctrl;
    sink.shape_shift = sh;
    sink.shape_mask = mask;
    for (i = 0; i < s->n; i++) {
        assert_true(s->plen[i] <= max_packet);
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
    }
    for (i = 0; i < r.n; i++)
        if (r.it[i].kind == MBC_BS_SHAPE) {
            assert_true(r.it[i].u.shape.applied);
            assert_int_equal(r.it[i].u.shape.iterations, iterations);
            pieces++;
        }
    assert_true(pieces >= 1);
    assert_memory_equal(mask, mask_ref, (nv + 7) / 8);
    for (v = 0; v < nv; v++)   /* the controls' shifts (the others' nibbles are not written) */
        if ((mask[v >> 3] >> (v & 7)) & 1)
            assert_int_equal((sh[v >> 1] >> (4 * (v & 1))) & 15, shift);
    assert_int_equal(mbc_bs_shape_build(m, ctrl, sh, mask, iterations, out), MBC_OK);
    assert_memory_equal(out, ref, 3u * nv * sizeof(*out));
    /* control vertices sit exactly at generic + their displacement */
    for (i = 0; i < (int)n; i++) {
        int32_t g[3];
        mbc_model_vertex(m, vert[i], g);
        for (k = 0; k < 3; k++)
            assert_int_equal(out[3u * vert[i] + k],
                             g[k] + (int32_t)bs_round_div(disp[i][k], 1 << shift) * (1 << shift));
    }
    printf("    %u vertices, %u controls, %d pieces in %d packets of <= %u bytes\n", nv, n, pieces, s->n, max_packet);
    trec_clear(&r);
    mbc_bsw_free(w);
    free(p);
    ts_free(s);
    free(vert); free(disp); free(ctrl); free(out); free(ref); free(mask); free(mask_ref);
    free(sh); free(sh_ref);
}

/* One sweep by hand on the octahedron: a free vertex becomes the rounded
 * weighted mean of its neighbours (eq 4.1), zero sweeps leave it generic. */
static void test_shape_spread_by_hand(void **state)
{
    tmodel tm;
    int16_t ctrl[18] = { 0 };
    mbc_q16_t out[18];
    uint8_t mask = 0x01 | 0x20;   /* vertices 0 and 5 */
    uint8_t sh[3] = { 0x00, 0x00, 0x20 };   /* vertex 5: q 2^2 */
    uint32_t first, count, e, k;
    int32_t g[3];
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    ctrl[0] = 6000; ctrl[1] = -3000; ctrl[2] = 100;
    ctrl[15] = -777; ctrl[16] = 4096; ctrl[17] = 1;
    assert_int_equal(mbc_bs_shape_build(&tm.m, ctrl, sh, &mask, 0, out), MBC_OK);
    mbc_model_vertex(&tm.m, 1, g);
    for (k = 0; k < 3; k++)
        assert_int_equal(out[3 + k], g[k]);
    mbc_model_vertex(&tm.m, 5, g);     /* a control: generic + q 2^shift */
    for (k = 0; k < 3; k++)
        assert_int_equal(out[15 + k], g[k] + ctrl[15 + k] * 4);
    assert_int_equal(mbc_bs_shape_build(&tm.m, ctrl, sh, &mask, 1, out), MBC_OK);
    mbc_model_neighbours(&tm.m, 1, &first, &count);
    for (k = 0; k < 3; k++) {
        int64_t acc = 0;
        for (e = first; e < first + count; e++) {
            uint16_t nb, wq;
            mbc_model_neighbour(&tm.m, e, &nb, &wq);
            /* vertex 1's neighbours: controls 0 and 5, free ones still 0 */
            acc += (int64_t)(nb == 0 ? ctrl[k] : nb == 5 ? ctrl[15 + k] * 4 : 0) * wq;
        }
        mbc_model_vertex(&tm.m, 1, g);
        assert_int_equal(out[3 + k], g[k] + (int32_t)((acc + 16384) >> 15));
    }
    assert_int_equal(mbc_bs_shape_build(NULL, ctrl, sh, &mask, 1, out), MBC_EINVAL);
    assert_int_equal(mbc_bs_shape_build(&tm.m, ctrl, NULL, &mask, 1, out), MBC_EINVAL);
    tmodel_free(&tm);
}

static void test_shape_octa(void **state)
{
    tmodel tm;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    shape_case(&tm, 50, 2, 8, 6, 6553);                  /* +-0.1 unit */
    shape_case(&tm, 50, 1, 0, 6, 6553);
    shape_case(&tm, 50, 1, 2, 2, 2 * 65536 - 4);         /* +-2 units at shift 2: |q| <= 32767 */
    tmodel_free(&tm);
}

static void test_shape_generic_head(void **state)
{
    tmodel tm;
    (void)state;
    if (tmodel_load(&tm, "generic_head.mbm") != 0) {
        printf("    generic_head.mbm absent: skipped\n");
        skip();
    }
    shape_case(&tm, 50, 1, 4, 6, 6553);      /* per-vertex deltas, many small pieces */
    shape_case(&tm, 400, 7, 32, 6, 6553);    /* sparse controls, spread */
    tmodel_free(&tm);
}

/* The writer keeps a displacement's coded value in 16 bits: at shift 0 a
 * displacement of 40000 (0.61 unit) is refused, at shift 1 it is sent as q =
 * 20000 and arrives exactly. */
static void test_shape_q_16_bits(void **state)
{
    tmodel tm;
    mbc_bsw_config c;
    mbc_bsw *w;
    tstream *s = ts_new();
    uint16_t vert[1] = { 1 };
    mbc_q16_t disp[1][3] = { { 40000, -40000, 32767 } };
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    mbc_bsw_default_config(&c, &tm.m);
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    assert_int_equal(mbc_bsw_set_shape(w, vert, (const mbc_q16_t(*)[3])disp, 1, 0, 0), MBC_EVALUE);
    disp[0][0] = disp[0][1] = 32767;
    assert_int_equal(mbc_bsw_set_shape(w, vert, (const mbc_q16_t(*)[3])disp, 1, 0, 0), MBC_OK);
    disp[0][0] = -32768;
    assert_int_equal(mbc_bsw_set_shape(w, vert, (const mbc_q16_t(*)[3])disp, 1, 0, 0), MBC_EVALUE);
    mbc_bsw_free(w);
    ts_free(s);
    shape_case(&tm, 60, 1, 1, 1, 40000);
    tmodel_free(&tm);
}

/* ---- texture ------------------------------------------------------------------- */

static void make_image(uint8_t *rgb, uint32_t w, uint32_t h, uint32_t seed)
{
    uint32_t x, y;
    rng_state = seed;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            uint8_t *p = rgb + 3 * (y * w + x);
            int32_t n = (int32_t)(rnd() % 9) - 4;
            int32_t face = ((x - w / 2) * (x - w / 2) + 4 * (y - h / 2) * (y - h / 2)) < w * w / 8;
            p[0] = (uint8_t)mbc_clamp32((int32_t)(face ? 200 : 60) + (int32_t)(x * 40 / w) + n, 0, 255);
            p[1] = (uint8_t)mbc_clamp32((int32_t)(face ? 150 : 80) + (int32_t)(y * 60 / h) + n, 0, 255);
            p[2] = (uint8_t)mbc_clamp32((int32_t)(face ? 120 : 140) + ((x / 8 + y / 8) % 2) * 30 + n, 0, 255);
        }
}

static double psnr565(const uint8_t *rgb, const uint16_t *tex, uint32_t n)
{
    double se = 0;
    uint32_t i, k;
    for (i = 0; i < n; i++) {
        int32_t c[3];
        bs_tex_expand565(tex[i], c);
        for (k = 0; k < 3; k++)
            se += (double)(c[k] - rgb[3 * i + k]) * (c[k] - rgb[3 * i + k]);
    }
    return se == 0 ? 99.0 : 10 * log10(255.0 * 255.0 * 3.0 * n / se);
}

static void texture_case(const tmodel *tm, uint32_t W, uint32_t H, uint32_t max_packet, uint32_t step, int lossy)
{
    uint8_t *rgb = malloc(3u * W * H);
    uint16_t *mirror = calloc(W * H, 2), *tex = calloc(W * H, 2);
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bs_parser *p = malloc(mbc_bs_parser_size_tex(W, H));   /* room for exactly this texture */
    mbc_bs_sink sink;
    uint32_t total = bs_tex_piece_total(W, H), layer0 = (W / 32) * (H / 32);
    int i, sent, dropped = 0;
    assert_non_null(p);
    assert_int_equal(mbc_bs_parser_init(p, mbc_bs_parser_size_tex(W, H), &tm->m), MBC_OK);
    make_image(rgb, W, H, W + H + step);
    mbc_bsw_default_config(&c, &tm->m);
    c.max_packet = max_packet;
    c.tex_width = (uint16_t)W;
    c.tex_height = (uint16_t)H;
    c.carousel = (uint8_t)lossy;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    assert_int_equal(mbc_bsw_set_texture(w, rgb, step, 2 * step, mirror), MBC_OK);
    assert_int_equal(mbc_bsw_pieces_pending(w), total);
    /* all pieces once, then (lossy case) the carousel repeats them */
    sent = lossy ? 0 : mbc_bsw_send_pieces(w, 0, 100000);
    assert_true(lossy || (sent > 0 && mbc_bsw_pieces_pending(w) == 0));
    memset(&sink, 0, sizeof(sink));
    sink.texture = tex;
    sink.tex_width = W;
    sink.tex_height = H;
    /* lossy: one packet at a time, 1 in 5 lost, the carousel repeating
     * pieces until the receiver has them all */
    while (lossy && mbc_bs_parser_tex_pieces(p) < total && s->n < 5000) {
        int before = s->n;
        assert_int_equal(mbc_bsw_send_pieces(w, 0, 1), 1);
        for (i = before; i < s->n; i++) {
            if (i > 0 && rnd() % 5 == 0) {
                dropped++;
                continue;
            }
            assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
        }
    }
    for (i = 0; i < s->n && !lossy; i++) {
        assert_true(s->plen[i] <= max_packet);
        if (lossy && i > 0 && rnd() % 5 == 0) {
            dropped++;
            continue;
        }
        assert_int_equal(tparse(p, s, i, &sink), MBC_OK);
        if (!lossy && mbc_bs_parser_tex_pieces(p) == layer0) {
            /* the coarse layer alone already covers the whole map */
            double q = psnr565(rgb, tex, W * H);
            printf("    layer 0 complete after %d packets: PSNR %.1f dB\n", i + 1, q);
            assert_true(q > 18);
        }
    }
    printf("    %ux%u texture, step %u, %u pieces, %d packets of <= %u bytes (%u bytes), %d dropped: "
           "%u pieces present, PSNR %.1f dB\n", W, H, step, total, s->n, max_packet, (unsigned)s->len, dropped,
           mbc_bs_parser_tex_pieces(p), psnr565(rgb, tex, W * H));
    {
        assert_int_equal(mbc_bs_parser_tex_pieces(p), total);
        /* bit exact: the receiver holds exactly what the writer's mirror holds */
        assert_memory_equal(tex, mirror, W * H * 2);
    }
    if (!lossy) {
        /* a parser with room for a smaller texture's pieces only: every
         * packet still checks out, no piece is applied */
        size_t n = mbc_bs_parser_size_tex(W / 2, H / 2);
        mbc_bs_parser *q = malloc(n);
        uint16_t *untouched = calloc(W * H, 2);
        assert_true(q && untouched && n < mbc_bs_parser_size_tex(W, H));
        assert_int_equal(mbc_bs_parser_init(q, n, &tm->m), MBC_OK);
        sink.texture = untouched;
        for (i = 0; i < s->n; i++)
            assert_int_equal(tparse(q, s, i, &sink), MBC_OK);
        assert_int_equal(mbc_bs_parser_tex_pieces(q), 0);
        for (i = 0; i < (int)(W * H); i++)
            assert_int_equal(untouched[i], 0);
        free(q);
        free(untouched);
    }
    mbc_bsw_free(w);
    free(p);
    ts_free(s);
    free(rgb); free(mirror); free(tex);
}

static void test_texture(void **state)
{
    tmodel tm;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    texture_case(&tm, 64, 32, 50, 4, 0);
    texture_case(&tm, 256, 128, 400, 6, 0);
    if (!tu_under_valgrind())
        texture_case(&tm, 256, 128, 50, 2, 0);
    rng_state = 99;
    texture_case(&tm, 64, 32, 60, 4, 1);
    tmodel_free(&tm);
}

/* ---- golden vectors ------------------------------------------------------------------ */

/* One line per item; every field, so that any change of the parse shows. */
static void dump_item(FILE *f, const mbc_bs_item *it)
{
    unsigned i;
    switch (it->kind) {
    case MBC_BS_PACKET:
        fprintf(f, "packet seq=%u lost=%u tick=%u session=%u new=%u segments=%u\n", it->u.packet.seq,
                it->u.packet.lost, it->u.packet.tick, it->u.packet.has_session, it->u.packet.new_session,
                it->u.packet.segments);
        break;
    case MBC_BS_SESSION:
        fprintf(f, "session minor=%u fps=%u id=%u model=%u crc=%08x out=%ux%u tex=%ux%u step=%u shifts=%u,%u,%u\n",
                it->u.session.version_minor, it->u.session.fps, it->u.session.session_id,
                (unsigned)it->u.session.model_id, (unsigned)it->u.session.model_crc, it->u.session.out_width,
                it->u.session.out_height, it->u.session.tex_width, it->u.session.tex_height,
                it->u.session.au_step_q4, it->u.session.rot_shift, it->u.session.trans_shift,
                it->u.session.scale_shift);
        break;
    case MBC_BS_FACE:
        fprintf(f, "face tick=%u start=%u dur=%u hold=%u kind=%u index=%u value=%d\n", it->tick,
                it->u.face.start_ms, it->u.face.duration_ms, it->u.face.hold_ms, it->u.face.kind,
                it->u.face.index, it->u.face.value_q16);
        break;
    case MBC_BS_MOTION:
        fprintf(f, "motion tick=%u start=%u dur=%u mask=%u", it->tick, it->u.motion.start_ms,
                it->u.motion.duration_ms, it->u.motion.mask);
        for (i = 0; i < BS_CHANNELS; i++)
            fprintf(f, " %d>%d", bs_pose_get(&it->u.motion.from, i), bs_pose_get(&it->u.motion.to, i));
        fprintf(f, "\n");
        break;
    case MBC_BS_REFRESH:
        fprintf(f, "refresh tick=%u", it->tick);
        if (it->u.refresh.has_pose)
            fprintf(f, " shape=%u/%u tex=%u/%u", it->u.refresh.shape_generation, it->u.refresh.shape_pieces,
                    it->u.refresh.tex_generation, it->u.refresh.tex_pieces);
        fprintf(f, " au %u..", it->u.refresh.au_first);
        for (i = it->u.refresh.au_first; i < (uint32_t)it->u.refresh.au_first + it->u.refresh.au_n; i++) {
            const mbc_anim_state *st = &it->u.refresh.state;
            fprintf(f, " %d", st->au_q16[i]);
            if (st->au_finish[i] > (it->tick ? it->tick - 1 : 0))
                fprintf(f, ">%d@%u", st->au_dst_q16[i], st->au_finish[i]);
        }
        if (!it->u.refresh.has_pose) {
            fprintf(f, "\n");
            break;
        }
        fprintf(f, " pose");
        for (i = 0; i < BS_CHANNELS; i++) {
            const mbc_anim_state *st = &it->u.refresh.state;
            fprintf(f, " %d", bs_pose_get(&st->pose, i));
            if (st->pose_finish[i] > (it->tick ? it->tick - 1 : 0))
                fprintf(f, ">%d@%u", bs_pose_get(&st->pose_to, i), st->pose_finish[i]);
        }
        fprintf(f, " busy=%u resting=%u\n", it->u.refresh.state.face_busy_until, it->u.refresh.state.resting);
        break;
    case MBC_BS_SHAPE:
        fprintf(f, "shape gen=%u piece=%u/%u iterations=%u controls=%u applied=%u\n", it->u.shape.generation,
                it->u.shape.piece, it->u.shape.count, it->u.shape.iterations, it->u.shape.controls,
                it->u.shape.applied);
        break;
    default:
        fprintf(f, "texture gen=%u piece=%u layer=%u at=%u,%u size=%u applied=%u\n", it->u.texture.generation,
                it->u.texture.piece, it->u.texture.layer, it->u.texture.x, it->u.texture.y, it->u.texture.size,
                it->u.texture.applied);
        break;
    }
}

typedef struct vec_sink {
    FILE *f;
} vec_sink;

static void vec_emit(void *user, const mbc_bs_item *it)
{
    dump_item(((vec_sink *)user)->f, it);
}

/* The vector streams: built by the writer from fixed inputs. */
static void build_vector(const tmodel *tm, int which, tstream *s, uint16_t *tex_out)
{
    mbc_bsw_config c;
    mbc_bsw *w;
    tev ev[120];
    int n;
    mbc_bsw_default_config(&c, &tm->m);
    c.session_id = 0x1234;
    c.max_packet = which == 0 ? 50 : 120;
    c.refresh_ms = 1000;
    c.carousel = 0;
    if (which == 2) {
        c.tex_width = 64;
        c.tex_height = 32;
    }
    w = mbc_bsw_new(&c, ts_out, s);
    assert_non_null(w);
    if (which == 1) {
        uint16_t v[3] = { 0, 2, 5 };
        mbc_q16_t d[3][3] = { { 1000, -2000, 300 }, { 0, 655, -655 }, { -6553, 0, 12 } };
        assert_int_equal(mbc_bsw_set_shape(w, v, (const mbc_q16_t(*)[3])d, 3, 16, 4), MBC_OK);
    }
    if (which == 2) {
        uint8_t rgb[64 * 32 * 3];
        make_image(rgb, 64, 32, 5);
        assert_int_equal(mbc_bsw_set_texture(w, rgb, 6, 12, tex_out), MBC_OK);
    }
    n = gen_events(&tm->m, 1000u + (uint32_t)which, which == 0 ? 120 : 30, ev, 25);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    if (which > 0)
        assert_true(mbc_bsw_send_pieces(w, 5000, 100) >= 0 && mbc_bsw_pieces_pending(w) == 0);
    mbc_bsw_free(w);
}

static void test_golden_vectors(void **state)
{
    static const char *names[] = { "octa_events", "octa_shape", "octa_texture" };
    const char *root = getenv("MBC_ROOT");
    int regen = getenv("MBC_REGEN_VECTORS") != NULL, which;
    tmodel tm;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    for (which = 0; which < 3; which++) {
        char path[1024], dump_path[1024];
        tstream *s = ts_new();
        uint8_t *golden, *want_dump;
        size_t glen, dlen, pos;
        char *got = NULL;
        size_t got_len = 0;
        FILE *f;
        vec_sink vs;
        mbc_bs_parser *p = tparser_new(&tm.m);
        mbc_bs_sink sink;
        uint16_t tex[64 * 32], mirror[64 * 32];
        build_vector(&tm, which, s, mirror);
        snprintf(path, sizeof path, "%s/tests/vectors/%s.mbs", root ? root : ".", names[which]);
        snprintf(dump_path, sizeof dump_path, "%s/tests/vectors/%s.txt", root ? root : ".", names[which]);
        if (regen) {
            f = fopen(path, "wb");
            assert_non_null(f);
            assert_int_equal(fwrite(s->buf, 1, s->len, f), s->len);
            fclose(f);
        }
        golden = tu_read_file(path, &glen);
        assert_non_null(golden);
        /* the writer still produces these exact bytes */
        assert_int_equal(glen, s->len);
        assert_memory_equal(golden, s->buf, glen);
        /* and the parser still reads them as the dump says */
        f = open_memstream(&got, &got_len);
        assert_non_null(f);
        vs.f = f;
        memset(&sink, 0, sizeof(sink));
        sink.emit = vec_emit;
        sink.user = &vs;
        if (which == 2) {
            memset(tex, 0, sizeof tex);
            sink.texture = tex;
            sink.tex_width = 64;
            sink.tex_height = 32;
        }
        for (pos = 0; pos < glen;) {
            int l = mbc_bs_packet_length(golden + pos, glen - pos);
            assert_true(l > 0);
            assert_int_equal(mbc_bs_parse_packet(p, golden + pos, (size_t)l, &sink), MBC_OK);
            pos += (size_t)l;
        }
        if (which == 2) {
            uint32_t crc = mbc_crc32(0, (const uint8_t *)tex, sizeof tex);
            assert_memory_equal(tex, mirror, sizeof tex);
            fprintf(f, "texture crc32=%08x\n", (unsigned)crc);
        }
        fclose(f);
        if (regen) {
            FILE *d = fopen(dump_path, "wb");
            assert_non_null(d);
            fwrite(got, 1, got_len, d);
            fclose(d);
            printf("    regenerated %s (%u bytes)\n", path, (unsigned)glen);
        }
        want_dump = tu_read_file(dump_path, &dlen);
        assert_non_null(want_dump);
        assert_int_equal(dlen, got_len);
        assert_memory_equal(want_dump, got, dlen);
        free(got);
        free(want_dump);
        free(golden);
        free(p);
        ts_free(s);
    }
    tmodel_free(&tm);
}

/* ---- crashers and mutations ------------------------------------------------------------ */

static void test_crashers_replay(void **state)
{
    const char *root = getenv("MBC_ROOT");
    char dir[1024];
    DIR *d;
    struct dirent *e;
    tmodel tm;
    int n = 0;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    snprintf(dir, sizeof dir, "%s/tests/crashers", root ? root : ".");
    d = opendir(dir);
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        char path[2048];
        uint8_t *data;
        size_t len;
        if (e->d_name[0] == '.' || strcmp(e->d_name, "README.md") == 0)
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        data = tu_read_file(path, &len);
        if (!data)
            continue;
        (void)fuzz_one(&tm.m, data, len);   /* must simply not crash */
        free(data);
        n++;
    }
    closedir(d);
    printf("    %d crasher inputs replayed\n", n);
    tmodel_free(&tm);
}

/* Random byte changes of real packets, resealed so they pass the CRC:
 * the parser accepts or rejects, never crashes or reads out of bounds. */
static void test_mutations(void **state)
{
    tmodel tm;
    tstream *s = ts_new();
    uint8_t *buf;
    int iters = tu_under_valgrind() ? 300 : 5000, it, accepted = 0;
    (void)state;
    assert_int_equal(tmodel_load(&tm, "octa.mbm"), 0);
    build_vector(&tm, 2, s, NULL);
    buf = malloc(s->len + 1);
    rng_state = 4242;
    for (it = 0; it < iters; it++) {
        size_t k, flips = 1 + rnd() % 4;
        buf[0] = (uint8_t)(1 | 2 | (rnd() & 4) | 8);
        memcpy(buf + 1, s->buf, s->len);
        for (k = 0; k < flips; k++)
            buf[1 + rnd() % s->len] ^= (uint8_t)(1u << (rnd() % 8));
        accepted += fuzz_one(&tm.m, buf, s->len + 1);
    }
    printf("    %d mutated streams, %d packets accepted\n", iters, accepted);
    free(buf);
    ts_free(s);
    tmodel_free(&tm);
}

/* ---- bits per event ---------------------------------------------------------------------- */

/* A regression guard on the coder's efficiency (the full measurement is
 * tests/bitstream_bench.c): typical AU streams cost well under 2 bytes an event. */
static void test_bits_per_event(void **state)
{
    tmodel tm;
    tev *ev = calloc(3000, sizeof(*ev));
    tstream *s = ts_new();
    mbc_bsw_config c;
    mbc_bsw *w;
    mbc_bsw_stats st;
    int n;
    double payload_bits, total_bits;
    (void)state;
    if (tmodel_load(&tm, "generic_head.mbm") != 0 && tmodel_load(&tm, "octa.mbm") != 0)
        fail();
    n = gen_events(&tm.m, 9, 3000, ev, 25);
    mbc_bsw_default_config(&c, &tm.m);
    c.max_packet = 200;
    c.refresh_ms = 0;
    w = mbc_bsw_new(&c, ts_out, s);
    assert_int_equal(write_events(w, ev, n), MBC_OK);
    mbc_bsw_get_stats(w, &st);
    payload_bits = 8.0 * (st.bytes - st.overhead_bytes) / st.events;
    total_bits = 8.0 * st.bytes / st.events;
    printf("    %s: %u events (random values, 1 %% step) in %u packets: %.1f payload bits/event, "
           "%.1f with packet overhead\n", tm.m.name, st.events, st.packets, payload_bits, total_bits);
    assert_true(payload_bits < 20.0);
    mbc_bsw_free(w);
    ts_free(s);
    free(ev);
    tmodel_free(&tm);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_octa),
        cmocka_unit_test(test_roundtrip_generic_head),
        cmocka_unit_test(test_refresh_and_late_join),
        cmocka_unit_test(test_loss),
        cmocka_unit_test(test_shape_spread_by_hand),
        cmocka_unit_test(test_shape_octa),
        cmocka_unit_test(test_shape_generic_head),
        cmocka_unit_test(test_shape_q_16_bits),
        cmocka_unit_test(test_texture),
        cmocka_unit_test(test_golden_vectors),
        cmocka_unit_test(test_sender_restart),
        cmocka_unit_test(test_mesh_changes_during_a_frame),
        cmocka_unit_test(test_crashers_replay),
        cmocka_unit_test(test_mutations),
        cmocka_unit_test(test_bits_per_event),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
