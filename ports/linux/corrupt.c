/* Channel damage and the recovery measurement (ports/linux/corrupt.h). */
#include "corrupt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/bitstream.h"
#include "mbc/decoder.h"
#include "crc32.h"
#include "mbc/error.h"
#include "stream_split.h"

/* ---- packets of a clean stream ------------------------------------------------- */

typedef struct scan_ctx {
    uint32_t last_event;
    int refresh;
} scan_ctx;

static void scan_emit(void *user, const mbc_bs_item *it)
{
    scan_ctx *c = (scan_ctx *)user;
    if (it->kind == MBC_BS_REFRESH)
        c->refresh = 1;
    else if ((it->kind == MBC_BS_FACE || it->kind == MBC_BS_MOTION) && it->tick > c->last_event)
        c->last_event = it->tick;
}

int mbc_stream_packets(const uint8_t *s, size_t len, const mbc_model *m, mbc_pkt_ref *pk, size_t cap,
                       size_t *count)
{
    size_t off = 0, n = 0;
    mbc_bs_parser *p = NULL;
    int rc = 0;
    if (m) {
        p = (mbc_bs_parser *)malloc(mbc_bs_parser_size());
        if (!p || mbc_bs_parser_init(p, mbc_bs_parser_size(), m) != MBC_OK) {
            free(p);
            return -1;
        }
    }
    while (off < len) {
        uint32_t tick;
        size_t l = mbc_stream_packet_at(s, len, off, &tick);
        if (!l || n >= cap) {
            rc = -1;
            break;
        }
        memset(&pk[n], 0, sizeof pk[n]);
        pk[n].off = off;
        pk[n].len = l;
        pk[n].tick = tick;
        pk[n].last_event_tick = tick;
        if (p) {
            scan_ctx c = { 0, 0 };
            mbc_bs_sink sink;
            memset(&sink, 0, sizeof sink);
            sink.emit = scan_emit;
            sink.user = &c;
            c.last_event = tick;
            if (mbc_bs_parse_packet(p, s + off, l, &sink) == MBC_OK) {
                pk[n].last_event_tick = c.last_event;
                pk[n].refresh = (uint8_t)c.refresh;
            }
        }
        off += l;
        n++;
    }
    free(p);
    *count = n;
    return rc;
}

/* ---- damage ---------------------------------------------------------------------- */

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *s)
{
    return (double)(splitmix(s) >> 11) * (1.0 / 9007199254740992.0);   /* [0, 1) */
}

/* Error-free bits before the next flipped one (geometric distribution). */
static uint64_t next_gap(uint64_t *s, double ber)
{
    double g;
    if (ber <= 0)
        return UINT64_MAX;
    if (ber >= 1)
        return 0;
    g = floor(log1p(-uniform(s)) / log1p(-ber));
    return g >= 1e18 ? UINT64_MAX : (uint64_t)g;
}

int mbc_corrupt(const uint8_t *in, size_t len, mbc_pkt_ref *pk, size_t n, const mbc_corrupt_params *p,
                uint8_t *out, size_t *out_len, mbc_corrupt_stats *st)
{
    uint64_t rng, gap;
    size_t i, o = 0, end;
    size_t *out_off;
    if (!in || !pk || !p || !out || !out_len || !st || !(p->ber >= 0 && p->ber <= 1) ||
        !(p->drop_pct >= 0 && p->drop_pct <= 100))
        return -1;
    out_off = (size_t *)malloc((n ? n : 1) * sizeof *out_off);
    if (!out_off)
        return -1;
    memset(st, 0, sizeof *st);
    st->packets = n;
    st->bytes_in = len;
    st->first_damaged = st->last_damaged = -1;
    rng = p->seed * 0x2545F4914F6CDD1Dull + 1;
    gap = next_gap(&rng, p->ber);
    end = p->win_to ? p->win_to : (size_t)-1;
    for (i = 0; i < n; i++) {
        int in_window = pk[i].off >= p->win_from && pk[i].off < end;
        pk[i].damage = MBC_DMG_NONE;
        pk[i].bits = 0;
        out_off[i] = (size_t)-1;
        if (in_window && p->drop_pct > 0 && uniform(&rng) * 100.0 < p->drop_pct) {
            pk[i].damage = MBC_DMG_DROP;
            st->dropped++;
            continue;
        }
        memcpy(out + o, in + pk[i].off, pk[i].len);
        out_off[i] = o;
        if (in_window) {
            uint64_t nb = 8u * (uint64_t)pk[i].len, pos = 0;
            while (gap < nb - pos) {
                pos += gap;
                out[o + pos / 8] ^= (uint8_t)(0x80u >> (pos % 8));
                pos++;
                pk[i].bits++;
                st->bits_flipped++;
                gap = next_gap(&rng, p->ber);
            }
            gap -= nb - pos;
            if (pk[i].bits) {
                pk[i].damage = MBC_DMG_BITS;
                st->damaged++;
            }
        }
        o += pk[i].len;
    }
    /* a stream may be copied past its packets (trailing bytes stay as they are) */
    if (n && pk[n - 1].off + pk[n - 1].len < len) {
        size_t tail = len - (pk[n - 1].off + pk[n - 1].len);
        memcpy(out + o, in + len - tail, tail);
        o += tail;
    }
    if (p->truncate >= 0 && (size_t)p->truncate < o) {
        o = (size_t)p->truncate;
        for (i = 0; i < n; i++)
            if (out_off[i] != (size_t)-1 && out_off[i] + pk[i].len > o) {
                if (pk[i].damage == MBC_DMG_BITS)
                    st->damaged--;
                pk[i].damage = MBC_DMG_CUT;
                st->cut++;
            }
    }
    for (i = 0; i < n; i++)
        if (pk[i].damage != MBC_DMG_NONE) {
            if (st->first_damaged < 0)
                st->first_damaged = (long)i;
            st->last_damaged = (long)i;
        }
    st->bytes_out = o;
    *out_len = o;
    free(out_off);
    return 0;
}

/* ---- lockstep decoding ---------------------------------------------------------- */

typedef struct run {
    const uint8_t *s;
    mbc_stream_packet *pk;
    size_t n, next;
    size_t skipped;
    void *mem;
    mbc_decoder *d;
    uint8_t *frame;
} run;

/* CRC-32 of the core (src/crc32.c, zlib's polynomial): one implementation for all. */
static uint32_t frame_crc32(const void *p, size_t n)
{
    return mbc_crc32(0, (const uint8_t *)p, n);
}


static int run_open(run *r, const mbc_model *m, const uint8_t *s, size_t len, unsigned w, unsigned h)
{
    mbc_decoder_config cfg;
    size_t size;
    memset(r, 0, sizeof *r);
    memset(&cfg, 0, sizeof cfg);
    cfg.width = (uint16_t)w;
    cfg.height = (uint16_t)h;
    cfg.band_lines = (uint16_t)h;
    cfg.format = MBC_PIX_RGB888;
    cfg.tex_width = 256;
    cfg.tex_height = 128;
    r->s = s;
    r->pk = (mbc_stream_packet *)malloc((len / MBC_BS_MIN_PACKET + 1) * sizeof *r->pk);
    size = mbc_decoder_size(m, &cfg);
    r->mem = size ? malloc(size) : NULL;
    r->frame = (uint8_t *)malloc((size_t)w * h * 3);
    if (!r->pk || !r->mem || !r->frame || mbc_decoder_init(&r->d, r->mem, size, m, &cfg) != MBC_OK ||
        mbc_decoder_set_output(r->d, r->frame, NULL, (size_t)w * 3, 1, NULL, NULL) != MBC_OK)
        return -1;
    r->n = mbc_stream_split(s, len, r->pk, len / MBC_BS_MIN_PACKET + 1, &r->skipped);
    return 0;
}

static void run_close(run *r)
{
    free(r->pk);
    free(r->mem);
    free(r->frame);
}

static void run_feed(run *r, uint32_t f)
{
    while (r->next < r->n && r->pk[r->next].tick <= f) {
        (void)mbc_decoder_feed(r->d, r->s + r->pk[r->next].off, r->pk[r->next].len);
        r->next++;
    }
}

/* CRC-32 of the animation state (every AU, the pose) and the picture. */
static uint32_t digest(const mbc_model *m, run *a, unsigned w, unsigned h)
{
    const mbc_anim *x = mbc_decoder_anim(a->d);
    uint8_t buf[4 * (MBC_MODEL_MAX_AUS + 8)];
    mbc_pose p;
    uint32_t i, k = 0, v[8];
    for (i = 0; i < m->au_count && i < MBC_MODEL_MAX_AUS; i++, k += 4) {
        uint32_t e = (uint32_t)mbc_anim_au_extension(x, i);
        buf[k] = (uint8_t)e;
        buf[k + 1] = (uint8_t)(e >> 8);
        buf[k + 2] = (uint8_t)(e >> 16);
        buf[k + 3] = (uint8_t)(e >> 24);
    }
    mbc_anim_pose(x, &p);
    v[0] = (uint32_t)p.rot[0];
    v[1] = (uint32_t)p.rot[1];
    v[2] = (uint32_t)p.rot[2];
    v[3] = (uint32_t)p.translate_q16[0];
    v[4] = (uint32_t)p.translate_q16[1];
    v[5] = (uint32_t)p.translate_q16[2];
    v[6] = (uint32_t)p.scale_q16;
    v[7] = frame_crc32(a->frame, (size_t)w * h * 3);
    for (i = 0; i < 8; i++, k += 4) {
        buf[k] = (uint8_t)v[i];
        buf[k + 1] = (uint8_t)(v[i] >> 8);
        buf[k + 2] = (uint8_t)(v[i] >> 16);
        buf[k + 3] = (uint8_t)(v[i] >> 24);
    }
    return frame_crc32(buf, k);
}

/* One frame: packets due, eq 6.1-6.2, the picture. MBC_OK or the render error. */
static int run_frame(run *r, uint32_t f)
{
    run_feed(r, f);
    mbc_decoder_advance(r->d);
    return mbc_decoder_render(r->d);
}

uint32_t mbc_stream_frames(const uint8_t *s, size_t len, uint32_t tail_frames)
{
    size_t off = 0;
    uint32_t last = 0;
    while (off < len) {
        uint32_t tick;
        size_t l = mbc_stream_packet_at(s, len, off, &tick);
        if (l) {
            last = tick > last ? tick : last;
            off += l;
        } else {
            off++;
        }
    }
    return last + tail_frames;
}

int mbc_trace_stream(const mbc_model *m, const uint8_t *s, size_t len, unsigned w, unsigned h, uint32_t frames,
                     mbc_trace *t)
{
    run a;
    mbc_decoder_stats st;
    uint32_t f;
    int rc = -1;
    memset(&a, 0, sizeof a);
    memset(t, 0, sizeof *t);
    t->w = w;
    t->h = h;
    t->digest = (uint32_t *)malloc((frames ? frames : 1) * sizeof *t->digest);
    if (!t->digest || run_open(&a, m, s, len, w, h) != 0)
        goto done;
    run_feed(&a, 0);
    for (f = 1; f <= frames; f++) {
        if (run_frame(&a, f) != MBC_OK)
            goto done;
        t->digest[f - 1] = digest(m, &a, w, h);
    }
    t->frames = frames;
    mbc_decoder_get_stats(a.d, &st);
    t->accepted = st.packets;
    rc = 0;
done:
    run_close(&a);
    if (rc != 0)
        mbc_trace_free(t);
    return rc;
}

void mbc_trace_free(mbc_trace *t)
{
    free(t->digest);
    t->digest = NULL;
    t->frames = 0;
}

int mbc_compare_trace(const mbc_model *m, const mbc_trace *ref, const uint8_t *bad, size_t bad_len,
                      const mbc_pkt_ref *pk, size_t n, mbc_recovery *r)
{
    run b;
    uint32_t f, end = ref->frames;
    mbc_decoder_stats st;
    long i, last_dmg = -1;
    memset(r, 0, sizeof *r);
    r->first_bad = r->last_bad = r->recovered_frame = -1;
    r->damage_end_tick = r->refresh_tick = r->packets_to_recover = -1;
    if (run_open(&b, m, bad, bad_len, ref->w, ref->h) != 0) {
        run_close(&b);
        return -1;
    }
    run_feed(&b, 0);
    for (f = 1; f <= end; f++) {
        int e = run_frame(&b, f);
        if (e != MBC_OK && !r->render_error)
            r->render_error = e;
        if (digest(m, &b, ref->w, ref->h) != ref->digest[f - 1]) {
            if (r->first_bad < 0)
                r->first_bad = (long)f;
            r->last_bad = (long)f;
            r->bad_frames++;
        }
    }
    r->frames = end;
    r->recovered_frame = r->last_bad < 0 ? 0 : r->last_bad < (long)end ? r->last_bad + 1 : -1;
    mbc_decoder_get_stats(b.d, &st);
    r->accepted = st.packets;
    r->rejected = st.rejected;
    r->skipped_bytes = (uint32_t)b.skipped;
    r->ref_accepted = ref->accepted;
    run_close(&b);
    for (i = 0; pk && i < (long)n; i++)
        if (pk[i].damage != MBC_DMG_NONE) {
            long t = (long)(pk[i].last_event_tick > pk[i].tick ? pk[i].last_event_tick : pk[i].tick);
            last_dmg = i;
            r->damage_end_tick = t > r->damage_end_tick ? t : r->damage_end_tick;
        }
    if (last_dmg >= 0) {
        for (i = last_dmg + 1; i < (long)n; i++)
            if (pk[i].refresh && (long)pk[i].tick >= r->damage_end_tick + 2) {
                r->refresh_tick = (long)pk[i].tick;
                break;
            }
        if (r->recovered_frame >= 0) {
            r->packets_to_recover = 0;
            for (i = last_dmg + 1; i < (long)n && (long)pk[i].tick <= r->recovered_frame; i++)
                r->packets_to_recover++;
            r->frames_to_recover = r->recovered_frame - (long)pk[last_dmg].tick;
            if (r->frames_to_recover < 0)
                r->frames_to_recover = 0;
        }
    }
    return 0;
}

int mbc_compare_decode(const mbc_model *m, const uint8_t *ref, size_t ref_len, const uint8_t *bad, size_t bad_len,
                       const mbc_pkt_ref *pk, size_t n, unsigned w, unsigned h, uint32_t tail_frames,
                       mbc_recovery *r)
{
    mbc_trace t;
    uint32_t frames = mbc_stream_frames(ref, ref_len, tail_frames), fb = mbc_stream_frames(bad, bad_len, tail_frames);
    int rc;
    /* a damaged time stamp that passed the CRC must not make the run endless */
    if (fb > frames && fb < frames + 100000u)
        frames = fb;
    if (mbc_trace_stream(m, ref, ref_len, w, h, frames, &t) != 0)
        return -1;
    rc = mbc_compare_trace(m, &t, bad, bad_len, pk, n, r);
    mbc_trace_free(&t);
    return rc;
}
