/* Benchmark (not a test): bit rate against AU error on real facial motion.
 *
 * The shared OpenFace track (shared/data/openface_AU_AMHUSE_10_3.txt: 17 AU
 * intensities 0..5 at 20 fps, 24.8 s) is mapped onto the generic head's AUs
 * (docs/openface-mapping.md), giving a target extension per model AU at
 * each source frame. An event extractor sends an AU event only when the
 * receiver's value would leave the tolerance band around the target at the
 * next frame; the event (destination, duration) is the one whose eq 6.1-6.2
 * ramp, and the hold at its destination after it, stay in the band for the
 * longest time (quantised by the session's AU step). The extractor keeps an
 * exact copy of the receiver's animation engine (closed loop), including
 * what the refresh points do to it. The packets are then decoded by the
 * real decoder (mbc_decoder_*), each AU sampled at the source frame times,
 * and the error measured in percent of each AU's range (max - min), pooled
 * over all mapped AUs and frames. Bits per second count every packet byte
 * (headers, session headers, CRCs, refresh points) over the track's length.
 *
 * Also the size of the demo clip's bitstream (models/demo_10s.anim, encoded
 * as mbc-enc does it, without texture).
 *
 *   bench_bitrate [--tol LIST] [--step-q4 N] [--refresh-ms MS] [--span-ms MS]
 *                 [--packet BYTES] [--dmax TICKS] [--hold TICKS] [--json FILE] [--quiet]
 *
 * (MBC_BENCH_DEBUG=1 names the first sample where the decoder differs from
 * the extractor's receiver model; the `mism` column counts them.)
 *
 * Prints a table and `BENCH key value` lines (scripts/bench.py). Without the
 * shared data file (path from $MBC_SHARED, default ../shared) the OpenFace
 * part is skipped and prints no OpenFace keys. Host only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bs_testlib.h"
#include "mbc/anim.h"
#include "mbc/decoder.h"
#include "script.h"

#define FPS 20
#define MAX_FRAMES 4096
#define MAX_TOLS 12
#define HOLD_SCAN 160            /* frames a destination's hold is followed when choosing it */

/* ---- OpenFace AUs -> model AUs (docs/openface-mapping.md) ----------------------- */

/* An OpenFace AU drives a model AU from its stationary extension towards
 * the model AU's max (dir +1) or min (dir -1): intensity 5 is the extreme. */
typedef struct of_term {
    int of_au;
    int dir;
} of_term;
typedef struct au_map {
    const char *model_au;
    int n;
    of_term t[2];
} au_map;

static const au_map MAP[] = {
    { "AU1L", 1, { { 1, -1 } } },    /* inner brow raiser: < 100 % raises the inner brow */
    { "AU1R", 1, { { 1, -1 } } },
    { "AU2L", 1, { { 2, -1 } } },    /* outer brow raiser */
    { "AU2R", 1, { { 2, -1 } } },
    { "AU4L", 1, { { 4, -1 } } },    /* brow lowerer: < 100 % pulls the brow down and in */
    { "AU4R", 1, { { 4, -1 } } },
    { "AU9L", 1, { { 9, -1 } } },    /* nose wrinkler: < 100 % lifts the nose wing */
    { "AU9R", 1, { { 9, -1 } } },
    { "AU10C", 1, { { 10, -1 } } },  /* upper lip raiser: < 100 % raises the lip */
    { "AU10L", 1, { { 10, -1 } } },
    { "AU10R", 1, { { 10, -1 } } },
    { "AU12L", 2, { { 12, -1 }, { 15, +1 } } }, /* puller < 100 % up and out; depressor > 100 % down */
    { "AU12R", 2, { { 12, -1 }, { 15, +1 } } },
    { "AU17C", 1, { { 17, +1 } } },  /* chin raiser: > 100 % raises the chin boss */
    { "AU20", 1, { { 20, +1 } } },   /* lip stretcher: > 100 % stretches towards the (left) corner */
    { "AU25", 1, { { 25, +1 } } },   /* lips part: > 100 % moves the lower lip's edge down */
    { "AU26", 1, { { 26, +1 } } },   /* jaw drop: 0 .. 100 % of the jaw's rotation */
    { "AU45L", 1, { { 45, -1 } } },  /* blink: 100 % open (rest) .. 20 % closed */
    { "AU45R", 1, { { 45, -1 } } },
};
#define MAP_N ((int)(sizeof MAP / sizeof MAP[0]))

typedef struct track {
    uint32_t n;                          /* frames, one a tick at FPS */
    uint32_t au_count;
    uint8_t mapped[MBC_MODEL_MAX_AUS];
    double range_q16[MBC_MODEL_MAX_AUS]; /* max - min, percent Q16 */
    int32_t min_q16[MBC_MODEL_MAX_AUS], max_q16[MBC_MODEL_MAX_AUS], stat_q16[MBC_MODEL_MAX_AUS];
    double x[MBC_MODEL_MAX_AUS][MAX_FRAMES]; /* target extension, percent Q16 */
} track;

static int load_openface(const mbc_model *m, track *t)
{
    char path[1024], line[8192], *tok;
    const char *p = tu_shared_path("data/openface_AU_AMHUSE_10_3.txt", path, sizeof path);
    FILE *fp = p ? fopen(p, "r") : NULL;
    int col_au[128], ncol = 0, c, i, k;
    uint32_t a;
    if (!fp)
        return -1;
    memset(t, 0, sizeof(*t));
    t->au_count = m->au_count;
    for (a = 0; a < m->au_count; a++) {
        mbc_au_info au;
        mbc_model_au(m, a, &au);
        t->min_q16[a] = au.min_pct * 65536;
        t->max_q16[a] = au.max_pct * 65536;
        t->stat_q16[a] = au.stationary_pct * 65536;
        t->range_q16[a] = (double)(au.max_pct - au.min_pct) * 65536.0;
    }
    if (!fgets(line, sizeof line, fp)) {
        fclose(fp);
        return -1;
    }
    for (tok = strtok(line, ","); tok && ncol < 128; tok = strtok(NULL, ",")) {
        while (*tok == ' ')
            tok++;
        col_au[ncol++] = strncmp(tok, "AU", 2) == 0 && strstr(tok, "_r") ? atoi(tok + 2) : -1;
    }
    while (t->n < MAX_FRAMES && fgets(line, sizeof line, fp)) {
        double v[128], inten[64];
        memset(inten, 0, sizeof inten);
        for (c = 0, tok = strtok(line, ","); tok && c < 128; tok = strtok(NULL, ","), c++)
            v[c] = atof(tok);
        if (c < ncol)
            break;
        for (c = 0; c < ncol; c++)
            if (col_au[c] > 0 && col_au[c] < 64)
                inten[col_au[c]] = v[c] < 0 ? 0 : v[c] > 5 ? 5 : v[c];
        for (a = 0; a < m->au_count; a++)
            t->x[a][t->n] = t->stat_q16[a];
        for (i = 0; i < MAP_N; i++) {
            int idx = mbc_model_find_au(m, MAP[i].model_au);
            double e;
            if (idx < 0)
                continue;
            t->mapped[idx] = 1;
            e = t->stat_q16[idx];
            for (k = 0; k < MAP[i].n; k++) {
                double ext = MAP[i].t[k].dir > 0 ? t->max_q16[idx] : t->min_q16[idx];
                e += inten[MAP[i].t[k].of_au] / 5.0 * (ext - t->stat_q16[idx]);
            }
            t->x[idx][t->n] = e < t->min_q16[idx] ? t->min_q16[idx] : e > t->max_q16[idx] ? t->max_q16[idx] : e;
        }
        t->n++;
    }
    fclose(fp);
    return t->n >= 2 ? 0 : -1;
}

/* ---- the extractor ---------------------------------------------------------------- */

typedef struct enc_params {
    double tol_pct;              /* band half-width, percent of each AU's range */
    uint8_t step_q4;             /* session AU step, 1/16 % */
    uint32_t refresh_ms, span_ms, max_packet;
    uint32_t dmax;               /* longest event duration, ticks */
    uint32_t hold_low, hold_to;  /* keep the facial queue busy: when its busy time ends within
                                    hold_low ticks, an event's hold takes it to hold_to ahead */
} enc_params;

typedef struct enc_result {
    uint32_t events, packets, bytes, overhead, refreshes;
    double bits_per_s, rms_pct, max_pct;
    uint32_t shadow_mismatch;    /* AU samples where the extractor's receiver model was wrong */
    uint32_t keepalive;          /* events sent only to keep the facial queue busy */
    double max_jump_pct;         /* largest jump of an AU at a refresh point, % of range */
} enc_result;

/* The writer's output: kept, and every packet checked by a parser. */
typedef struct enc_ctx {
    tstream *s;
    mbc_bs_parser *parser;
} enc_ctx;

static void enc_out(void *user, const uint8_t *pkt, size_t len)
{
    enc_ctx *c = user;
    ts_out(c->s, pkt, len);
    if (mbc_bs_parse_packet(c->parser, pkt, len, NULL) != MBC_OK)
        abort();
}

static mbc_anim *anim_new(const mbc_model *m, size_t *size)
{
    mbc_anim *a;
    *size = mbc_anim_size(m->vertex_count, m->triangle_count);
    a = malloc(*size);
    if (!a || mbc_anim_init(a, *size, m, FPS) != MBC_OK)
        abort();
    return a;
}

/* Exactly eq 6.1-6.2 as the engine computes it: the value at frame `now`
 * of an AU that started towards dst at frame `start` from v0, finishing at
 * `finish`; one step from v. */
static int32_t ramp_step(int32_t v, int32_t dst, uint32_t finish, uint32_t now)
{
    if (v == dst)
        return v;
    if (finish <= now)
        return dst;
    return v + (int32_t)(((int64_t)dst - v) / (int64_t)(finish - (now - 1)));
}

/* Choose an event for AU a starting at tick k from value c0: the duration
 * and quantised destination whose ramp and then hold stay within tol of the
 * target longest (ties: smaller squared error). Returns the duration. */
static uint32_t plan(const track *t, uint32_t a, uint32_t k, int32_t c0, double tol, int32_t step, uint32_t dmax,
                     int32_t *dst_out)
{
    const double *x = t->x[a];
    uint32_t dur, best_dur = 0, best_cover = 0, tt;
    double best_sse = 0;
    int32_t best_dst = 0;
    for (dur = 1; dur <= dmax && k + dur < t->n; dur++) {
        double lo = t->min_q16[a], hi = t->max_q16[a];
        int64_t q, qlo, qhi;
        /* the continuous cone of destinations: v_t ~ c0 + (dst - c0) (t - k) / dur */
        for (tt = k + 1; tt <= k + dur; tt++) {
            double r = (double)(tt - k) / dur;
            double l = c0 + (x[tt] - tol - c0) / r, h = c0 + (x[tt] + tol - c0) / r;
            lo = l > lo ? l : lo;
            hi = h < hi ? h : hi;
        }
        if (lo > hi + step)
            break;                       /* empty for every longer duration too */
        qlo = (int64_t)ceil(lo / step) - 1;
        qhi = (int64_t)floor(hi / step) + 1;
        for (q = qlo; q <= qhi; q++) {
            int32_t dst = (int32_t)(q * step), v = c0;
            uint32_t finish = k + dur, cover;
            double sse = 0;
            int ok = 1;
            if (dst < t->min_q16[a] || dst > t->max_q16[a])
                continue;
            for (tt = k + 1; tt <= finish && ok; tt++) {
                v = ramp_step(v, dst, finish, tt);
                ok = fabs(v - x[tt]) <= tol;
                sse += (v - x[tt]) * (v - x[tt]);
            }
            if (!ok)
                continue;
            for (tt = finish + 1; tt < t->n && tt <= finish + HOLD_SCAN && fabs(dst - x[tt]) <= tol; tt++)
                sse += (dst - x[tt]) * (dst - x[tt]);
            cover = tt - k;
            if (cover > best_cover || (cover == best_cover && sse < best_sse)) {
                best_cover = cover;
                best_sse = sse;
                best_dur = dur;
                best_dst = dst;
            }
        }
    }
    if (!best_dur) {                     /* the step is coarser than the band: nearest value */
        double v = x[k + 1] / step;
        best_dur = 1;
        best_dst = (int32_t)(floor(v + 0.5) * step);
        best_dst = best_dst < t->min_q16[a] ? t->min_q16[a] : best_dst > t->max_q16[a] ? t->max_q16[a] : best_dst;
    }
    *dst_out = best_dst;
    return best_dur;
}

/* Decode a captured stream with the real decoder (no rendering) and sample
 * every AU at every source frame: out[a][f]. */
static void decode_stream(const mbc_model *m, const tstream *s, uint32_t frames, int32_t (*out)[MAX_FRAMES],
                          mbc_decoder_stats *st)
{
    mbc_decoder_config cfg = { 64, 48, 48, MBC_PIX_RGB565, 0, 0, 0, 0 };
    size_t size = mbc_decoder_size(m, &cfg);
    void *mem = malloc(size);
    mbc_decoder *d;
    int next = 0;
    uint32_t f, a;
    if (!mem || mbc_decoder_init(&d, mem, size, m, &cfg) != MBC_OK)
        abort();
    for (f = 0; f < frames; f++) {
        for (; next < s->n; next++) {
            uint16_t seq;
            uint32_t tick;
            if (mbc_bs_packet_peek(s->buf + s->off[next], s->plen[next], &seq, &tick) != MBC_OK)
                abort();
            if (tick > f)
                break;
            (void)mbc_decoder_feed(d, s->buf + s->off[next], s->plen[next]);
        }
        if (f > 0)
            mbc_decoder_advance(d);
        for (a = 0; a < m->au_count; a++)
            out[a][f] = mbc_anim_au_extension(mbc_decoder_anim(d), a);
    }
    mbc_decoder_get_stats(d, st);
    free(mem);
}

static int32_t (*dec_val)[MAX_FRAMES];
static int32_t (*shadow_val)[MAX_FRAMES];

/* The extractor's state: the writer, and `shadow`, an exact copy of the
 * receiver's engine (mbc_dec's schedule: packets of tick k fed after frame
 * k - 1, then frame k computed). `busy` mirrors the engine's facial-queue
 * busy time (SPEC 6.4: the face returns to rest when the queue runs out and
 * that time has passed), which the extractor keeps from lapsing. */
typedef struct extractor {
    const mbc_model *m;
    const enc_params *p;
    mbc_bsw *w;
    enc_ctx ctx;
    size_t asz;
    mbc_anim *shadow, *snap, *pred;
    int32_t step;
    const mbc_bsw_config *cfg;
    uint32_t busy;               /* after the events popped so far */
    uint32_t busy_pending;       /* ... and those of the current tick */
    mbc_face_event now_ev[MBC_MODEL_MAX_AUS * 4];
    int n_now;
    double max_jump;             /* largest change a refresh point made to an AU, % of range */
} extractor;

static uint32_t ev_busy(const mbc_face_event *e)
{
    uint32_t s = bs_ms_to_ticks(e->start_ms, FPS), d = bs_ms_to_ticks(e->duration_ms, FPS);
    return s + (d ? d : 1) + bs_ms_to_ticks(e->hold_ms, FPS);   /* finish >= the pop frame s + 1 */
}

static uint32_t umax(uint32_t a, uint32_t b) { return a > b ? a : b; }

/* Send an AU event at tick k; returns 1 when it opened a refresh point
 * (the shadow then holds what the receiver has after it). */
static int send_event(extractor *x, uint32_t k, const mbc_face_event *e)
{
    mbc_bsw_stats st;
    uint32_t before;
    mbc_bsw_get_stats(x->w, &st);
    before = st.refreshes;
    if (mbc_bsw_face(x->w, e) != MBC_OK || mbc_anim_push_face(x->shadow, e) != MBC_OK ||
        x->n_now >= (int)(sizeof x->now_ev / sizeof x->now_ev[0]))
        abort();
    x->now_ev[x->n_now++] = *e;
    x->busy_pending = umax(x->busy_pending, ev_busy(e));
    mbc_bsw_get_stats(x->w, &st);
    if (st.refreshes != before) {
        /* a refresh point at tick k: the receiver fed it after frame k - 1
         * and took its own state there, quantised (docs/bitstream.md REFRESH;
         * the writer's receiver model is that receiver), then computed frame k */
        const mbc_model *m = x->m;
        mbc_anim_state as;
        uint32_t i;
        int j;
        if (k > 0)
            memcpy(x->shadow, x->snap, x->asz);
        mbc_anim_get_state(x->shadow, &as);
        for (i = 0; i < m->au_count; i++) {
            mbc_au_info au;
            int32_t v = (int32_t)(bs_round_div(as.au_q16[i], x->step) * x->step);
            mbc_model_au(m, i, &au);
            x->max_jump = fmax(x->max_jump, fabs((double)v - mbc_anim_au_extension(x->snap, i)) / 65536.0 *
                                                100.0 / (au.max_pct - au.min_pct));
            as.au_q16[i] = v;
            as.au_dst_q16[i] = (int32_t)(bs_round_div(as.au_dst_q16[i], x->step) * x->step);
        }
        for (i = 0; i < MBC_POSE_CHANNELS; i++) {
            int32_t cs = 1 << (i < 3 ? x->cfg->rot_shift : i < 6 ? x->cfg->trans_shift : x->cfg->scale_shift);
            bs_pose_set(&as.pose, i, (int32_t)(bs_round_div(bs_pose_get(&as.pose, i), cs) * cs));
            bs_pose_set(&as.pose_to, i, (int32_t)(bs_round_div(bs_pose_get(&as.pose_to, i), cs) * cs));
        }
        if (mbc_anim_set_state(x->shadow, &as, 0, m->au_count, 1) != MBC_OK)
            abort();
        if (k > 0) {
            mbc_anim_step(x->shadow);
            for (j = 0; j < x->n_now; j++)
                if (mbc_anim_push_face(x->shadow, &x->now_ev[j]) != MBC_OK)
                    abort();
        }
        x->busy_pending = x->busy;
        for (j = 0; j < x->n_now; j++)
            x->busy_pending = umax(x->busy_pending, ev_busy(&x->now_ev[j]));
        return 1;
    }
    return 0;
}

static void encode_track(const mbc_model *m, const track *t, const enc_params *p, enc_result *r)
{
    static extractor x;
    mbc_bsw_config cfg;
    mbc_bsw_stats st;
    mbc_decoder_stats dstats;
    uint32_t k, a;
    double tol[MBC_MODEL_MAX_AUS], sum2 = 0, maxe = 0;
    uint32_t count = 0;
    memset(&x, 0, sizeof x);
    memset(r, 0, sizeof(*r));
    x.m = m;
    x.p = p;
    x.step = (int32_t)p->step_q4 * 4096;
    x.cfg = &cfg;
    x.shadow = anim_new(m, &x.asz);
    x.snap = anim_new(m, &x.asz);
    x.pred = anim_new(m, &x.asz);
    x.ctx.s = ts_new();
    x.ctx.parser = tparser_new(m);
    mbc_bsw_default_config(&cfg, m);
    cfg.fps = FPS;
    cfg.au_step_q4 = p->step_q4;
    cfg.refresh_ms = p->refresh_ms;
    cfg.max_span_ms = p->span_ms;
    cfg.max_packet = p->max_packet;
    if (!(x.w = mbc_bsw_new(&cfg, enc_out, &x.ctx)))
        abort();
    for (a = 0; a < t->au_count; a++)
        tol[a] = p->tol_pct / 100.0 * t->range_q16[a];
    memcpy(x.snap, x.shadow, x.asz);
    for (k = 0; k + 1 < t->n; k++) {
        int again, guard = 0;
        /* shadow: the receiver after computing frame k, events up to tick k - 1 started */
        x.n_now = 0;
        x.busy_pending = x.busy;
        do {
            again = 0;
            memcpy(x.pred, x.shadow, x.asz);
            mbc_anim_step(x.pred);               /* frame k + 1 with nothing new */
            for (a = 0; a < t->au_count && !again; a++) {
                mbc_face_event e;
                uint32_t dur, hold = 0;
                int32_t dst;
                if (!t->mapped[a] || fabs(mbc_anim_au_extension(x.pred, a) - t->x[a][k + 1]) <= tol[a])
                    continue;
                dur = plan(t, a, k, mbc_anim_au_extension(x.shadow, a), tol[a], x.step, p->dmax, &dst);
                /* keep the facial queue busy ahead (cheaper than a keep-alive event) */
                if (x.busy_pending < k + p->hold_low && p->hold_to > dur)
                    hold = p->hold_to - dur;
                memset(&e, 0, sizeof e);
                e.kind = MBC_FACE_AU;
                e.index = (uint16_t)a;
                e.start_ms = bs_ticks_to_ms(k, FPS);
                e.duration_ms = bs_ticks_to_ms(dur, FPS);
                e.hold_ms = bs_ticks_to_ms(hold, FPS);
                e.value_q16 = dst;
                again = send_event(&x, k, &e);
            }
        } while (again && ++guard < 4);
        if (x.busy_pending <= k) {
            /* the queue would run out at frame k + 1: an event that changes
             * nothing (an AU at rest at a quantised value, to itself) */
            for (a = 0; a < t->au_count; a++) {
                int32_t v = mbc_anim_au_extension(x.shadow, a);
                if (t->mapped[a] && v % x.step == 0) {
                    mbc_face_event e;
                    memset(&e, 0, sizeof e);
                    e.kind = MBC_FACE_AU;
                    e.index = (uint16_t)a;
                    e.start_ms = bs_ticks_to_ms(k, FPS);
                    e.hold_ms = bs_ticks_to_ms(p->hold_to, FPS);
                    e.value_q16 = v;
                    (void)send_event(&x, k, &e);
                    r->keepalive++;
                    break;
                }
            }
        }
        for (a = 0; a < t->au_count; a++)
            shadow_val[a][k] = mbc_anim_au_extension(x.shadow, a);
        memcpy(x.snap, x.shadow, x.asz);
        mbc_anim_step(x.shadow);
        x.busy = x.busy_pending;
    }
    for (a = 0; a < t->au_count; a++)
        shadow_val[a][t->n - 1] = mbc_anim_au_extension(x.shadow, a);
    mbc_bsw_flush(x.w);
    mbc_bsw_get_stats(x.w, &st);
    r->events = st.events;
    r->packets = st.packets;
    r->bytes = st.bytes;
    r->overhead = st.overhead_bytes;
    r->refreshes = st.refreshes;
    r->max_jump_pct = x.max_jump;
    r->bits_per_s = 8.0 * st.bytes * FPS / t->n;
    decode_stream(m, x.ctx.s, t->n, dec_val, &dstats);
    if (dstats.rejected || dstats.packets != st.packets)
        abort();
    for (a = 0; a < t->au_count; a++) {
        if (!t->mapped[a])
            continue;
        for (k = 0; k < t->n; k++) {
            double e = (dec_val[a][k] - t->x[a][k]) / t->range_q16[a] * 100.0;
            sum2 += e * e;
            if (k > 0)
                maxe = fabs(e) > maxe ? fabs(e) : maxe;
            count++;
            if (dec_val[a][k] != shadow_val[a][k] && !r->shadow_mismatch++ && getenv("MBC_BENCH_DEBUG"))
                fprintf(stderr, "mismatch AU %u frame %u: decoder %.3f shadow %.3f\n", a, k, dec_val[a][k] / 65536.0,
                        shadow_val[a][k] / 65536.0);
        }
    }
    r->rms_pct = sqrt(sum2 / count);
    r->max_pct = maxe;
    mbc_bsw_free(x.w);
    ts_free(x.ctx.s);
    free(x.ctx.parser);
    free(x.shadow);
    free(x.snap);
    free(x.pred);
}

/* RMS error of a receiver that shows the rest pose all along (no AU data). */
static double rest_rms(const track *t)
{
    double s = 0;
    uint32_t a, k, n = 0;
    for (a = 0; a < t->au_count; a++)
        for (k = 0; t->mapped[a] && k < t->n; k++, n++) {
            double e = (t->stat_q16[a] - t->x[a][k]) / t->range_q16[a] * 100.0;
            s += e * e;
        }
    return n ? sqrt(s / n) : 0;
}

/* ---- the demo clip ------------------------------------------------------------------ */

static int demo(const mbc_model *m, uint32_t *bytes, double *bits_per_s)
{
    static mbc_face_event faces[4096];
    static mbc_motion_event motions[4096];
    char path[1024];
    const char *root = getenv("MBC_ROOT");
    mbc_script s;
    mbc_bsw_config cfg;
    mbc_bsw_stats st;
    mbc_bsw *w;
    size_t fi = 0, mi = 0;
    FILE *f;
    int rc;
    snprintf(path, sizeof path, "%s/models/demo_10s.anim", root ? root : ".");
    mbc_script_init(&s, faces, 4096, motions, 4096);
    if (!(f = fopen(path, "r")))
        return -1;
    rc = mbc_script_parse_file(&s, f, path, m);
    fclose(f);
    if (rc != MBC_OK) {
        fprintf(stderr, "bench_bitrate: %s\n", s.error);
        return -1;
    }
    /* as mbc-enc: default writer, the script's frame rate, no texture */
    mbc_bsw_default_config(&cfg, m);
    cfg.fps = (uint8_t)(s.fps ? s.fps : 25);
    if (!(w = mbc_bsw_new(&cfg, NULL, NULL)))
        return -1;
    while (fi < s.face_count || mi < s.motion_count) {
        int take_face = mi >= s.motion_count || (fi < s.face_count && faces[fi].start_ms <= motions[mi].start_ms);
        if ((take_face ? mbc_bsw_face(w, &faces[fi++]) : mbc_bsw_motion(w, &motions[mi++])) != MBC_OK) {
            mbc_bsw_free(w);
            return -1;
        }
    }
    mbc_bsw_flush(w);
    mbc_bsw_get_stats(w, &st);
    mbc_bsw_free(w);
    *bytes = st.bytes;
    *bits_per_s = s.end_ms ? st.bytes * 8000.0 / s.end_ms : 0;
    return 0;
}

/* ---- main ----------------------------------------------------------------------------- */

typedef struct figure {
    char key[96];
    double v;
} figure;
static figure figs[64];
static int nfigs;

static void bench(const char *key, double v)
{
    printf("BENCH %s %.6g\n", key, v);
    if (nfigs < 64) {
        snprintf(figs[nfigs].key, sizeof figs[nfigs].key, "%s", key);
        figs[nfigs++].v = v;
    }
}

/* Session AU step for a tolerance: about the band's half-width on the
 * smallest-range AU (30 %), so that a destination fits every band; and a
 * divisor of 100 % (1600 sixteenths), so that a refresh point carries the
 * stationary extension of a resting AU exactly (Q(100 %) x step = 100 %). */
static uint8_t auto_step(double tol_pct)
{
    double q4 = tol_pct / 100.0 * 30.0 * 16.0;
    int s;
    for (s = q4 > 64 ? 64 : (int)q4; s > 1; s--)
        if (1600 % s == 0)
            break;
    return (uint8_t)(s < 1 ? 1 : s);
}

int main(int argc, char **argv)
{
    static track t;
    double tols[MAX_TOLS] = { 1, 2, 3, 4, 6, 8 };
    int ntols = 6, i, quiet = 0, step_q4 = 0;
    const char *json = NULL;
    enc_params p;
    tmodel tm;
    uint32_t demo_bytes;
    double demo_bps;
    memset(&p, 0, sizeof p);
    p.refresh_ms = 2000;
    p.span_ms = 1000;
    p.max_packet = 100;
    p.dmax = 64;
    p.hold_low = 20;
    p.hold_to = 40;
    for (i = 1; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(argv[i], "--tol") && v) {
            char *e, *s = argv[++i];
            for (ntols = 0; ntols < MAX_TOLS && *s; s = *e ? e + 1 : e) {
                tols[ntols++] = strtod(s, &e);
                if (e == s)
                    return 2;
            }
        } else if (!strcmp(argv[i], "--step-q4") && v) {
            step_q4 = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--refresh-ms") && v) {
            p.refresh_ms = (uint32_t)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--span-ms") && v) {
            p.span_ms = (uint32_t)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--packet") && v) {
            p.max_packet = (uint32_t)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--dmax") && v) {
            p.dmax = (uint32_t)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--hold") && v) {
            p.hold_low = (uint32_t)atoi(argv[++i]);
            p.hold_to = 2 * p.hold_low;
        } else if (!strcmp(argv[i], "--json") && v) {
            json = argv[++i];
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else {
            fprintf(stderr, "usage: bench_bitrate [--tol 1,2,4] [--step-q4 N] [--refresh-ms MS] [--span-ms MS]\n"
                            "                     [--packet BYTES] [--dmax TICKS] [--hold TICKS] [--json FILE]\n"
                            "                     [--quiet]\n");
            return 2;
        }
    }
    if (tmodel_load(&tm, "generic_head.mbm") != 0) {
        fprintf(stderr, "bench_bitrate: generic_head.mbm not found (make models)\n");
        return 1;
    }
    dec_val = malloc(sizeof(*dec_val) * MBC_MODEL_MAX_AUS);
    shadow_val = malloc(sizeof(*shadow_val) * MBC_MODEL_MAX_AUS);
    if (!dec_val || !shadow_val)
        return 1;
    if (load_openface(&tm.m, &t) == 0) {
        enc_result res[MAX_TOLS];
        int best = -1;
        if (!quiet) {
            printf("OpenFace AMHUSE 10_3: %u frames at %d fps (%.2f s), %d model AUs driven; rest pose only: "
                   "RMS %.2f %% of range\n", t.n, FPS, t.n / (double)FPS, MAP_N, rest_rms(&t));
            printf("refresh %u ms, packet span %u ms, packets <= %u B, durations <= %u ticks\n", p.refresh_ms,
                   p.span_ms, p.max_packet, p.dmax);
            printf("%6s %6s %6s %5s %5s %4s %6s %6s %7s %6s %6s %6s %5s %5s\n", "tol %", "step %", "events", "ev/s",
                   "pkts", "refr", "bytes", "ovhd B", "bit/s", "RMS %", "max %", "jump %", "keep", "mism");
        }
        for (i = 0; i < ntols; i++) {
            char key[96];
            p.tol_pct = tols[i];
            p.step_q4 = (uint8_t)(step_q4 ? step_q4 : auto_step(tols[i]));
            encode_track(&tm.m, &t, &p, &res[i]);
            if (!quiet)
                printf("%6.2f %6.3f %6u %5.1f %5u %4u %6u %6u %7.1f %6.3f %6.2f %6.2f %5u %5u\n", tols[i],
                       p.step_q4 / 16.0, res[i].events, res[i].events * (double)FPS / t.n, res[i].packets,
                       res[i].refreshes, res[i].bytes, res[i].overhead, res[i].bits_per_s, res[i].rms_pct,
                       res[i].max_pct, res[i].max_jump_pct, res[i].keepalive, res[i].shadow_mismatch);
            snprintf(key, sizeof key, "bitrate.openface.tol%d.bits_per_s", (int)lround(tols[i] * 10));
            bench(key, res[i].bits_per_s);
            snprintf(key, sizeof key, "bitrate.openface.tol%d.rms_au_err_pct", (int)lround(tols[i] * 10));
            bench(key, res[i].rms_pct);
            /* recommended: the finest tolerance that meets 300 bit/s */
            if (res[i].bits_per_s <= 300 && res[i].rms_pct <= 3 && (best < 0 || res[i].rms_pct < res[best].rms_pct))
                best = i;
        }
        if (best < 0)
            best = ntols - 1;
        if (!quiet) {
            /* what the refresh points and the packet span cost at that tolerance */
            static const uint32_t alt[3][2] = { { 0, 1000 }, { 5000, 5000 }, { 0, 5000 } };
            enc_params q = p;
            int j;
            printf("recommended: tolerance %.2f %% of range; at that tolerance with other writer settings:\n",
                   tols[best]);
            q.tol_pct = tols[best];
            q.step_q4 = (uint8_t)(step_q4 ? step_q4 : auto_step(tols[best]));
            for (j = 0; j < 3; j++) {
                enc_result e;
                q.refresh_ms = alt[j][0];
                q.span_ms = alt[j][1];
                encode_track(&tm.m, &t, &q, &e);
                printf("  refresh %5u ms, span %4u ms: %4u packets, %5u bytes (%4u overhead), %6.1f bit/s, "
                       "RMS %.3f %%\n", q.refresh_ms, q.span_ms, e.packets, e.bytes, e.overhead, e.bits_per_s,
                       e.rms_pct);
            }
        }
        bench("bitrate.openface.bits_per_s", res[best].bits_per_s);
        bench("bitrate.openface.rms_au_err_pct", res[best].rms_pct);
    } else if (!quiet) {
        printf("bench_bitrate: OpenFace track not found under $MBC_SHARED: skipped\n");
    }
    if (demo(&tm.m, &demo_bytes, &demo_bps) == 0) {
        bench("bitrate.demo.script_bytes", demo_bytes);
        bench("bitrate.demo.bits_per_s", demo_bps);
    } else {
        fprintf(stderr, "bench_bitrate: models/demo_10s.anim not encoded (MBC_ROOT?)\n");
    }
    if (json) {
        FILE *f = fopen(json, "w");
        if (!f)
            return 1;
        fprintf(f, "{\n");
        for (i = 0; i < nfigs; i++)
            fprintf(f, " \"%s\": %.6g%s\n", figs[i].key, figs[i].v, i + 1 < nfigs ? "," : "");
        fprintf(f, "}\n");
        fclose(f);
    }
    free(dec_val);
    free(shadow_val);
    tmodel_free(&tm);
    return 0;
}
