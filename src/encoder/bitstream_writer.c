/* Bitstream writer: configuration, packets (header, session header, CRC),
 * events and refresh points. Segments are encoded straight into the open
 * packet; one that makes the packet too big is undone from a snapshot and
 * goes into the next packet. Host only. */
#include <stdlib.h>
#include <string.h>

#include "writer_internal.h"
#include "bs_texture.h"
#include "mbc/error.h"
#include "packet.h"

#define TRY(x) do { int rc_ = (x); if (rc_ < 0) return rc_; } while (0)

void mbc_bsw_default_config(mbc_bsw_config *c, const mbc_model *m)
{
    memset(c, 0, sizeof(*c));
    c->model = m;
    c->session_id = 1;
    c->fps = 25;
    c->out_width = 176;
    c->out_height = 144;
    c->max_packet = 100;
    c->au_step_q4 = 16;
    c->rot_shift = 6;
    c->trans_shift = 10;
    c->scale_shift = 8;
    c->refresh_ms = 2000;
    c->max_span_ms = 1000;
    c->carousel = 1;
}

static void put16(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static void put32(uint8_t *p, uint32_t v) { put16(p, v); put16(p + 2, v >> 16); }

static int log2_of(uint32_t v)
{
    int k = 0;
    while ((1u << k) < v)
        k++;
    return (1u << k) == v ? k : -1;
}

static int make_session(mbc_bsw *w)
{
    const mbc_bsw_config *c = &w->cfg;
    uint8_t *r = w->session_raw;
    int lw = c->tex_width ? log2_of(c->tex_width) : 0, lh = c->tex_height ? log2_of(c->tex_height) : 0;
    if ((c->tex_width == 0) != (c->tex_height == 0) ||
        (c->tex_width && (lw < 5 || lw > 9 || lh < 5 || lh > 8)))
        return MBC_EVALUE;
    memcpy(r, "MBCS", 4);
    r[4] = MBC_BS_VERSION_MINOR;
    r[5] = c->fps;
    put16(r + 6, c->session_id);
    put32(r + 8, c->model->model_id);
    put32(r + 12, c->model->crc);
    put16(r + 16, c->out_width);
    put16(r + 18, c->out_height);
    r[20] = (uint8_t)(c->tex_width ? (lw << 4) | lh : 0);
    r[21] = c->au_step_q4;
    r[22] = (uint8_t)((c->rot_shift << 4) | c->trans_shift);
    r[23] = (uint8_t)(c->scale_shift << 4);
    /* the writer holds itself to the parser's checks */
    return bs_session_parse(r, &w->sess);
}

mbc_bsw *mbc_bsw_new(const mbc_bsw_config *c, mbc_bsw_output out, void *user)
{
    mbc_bsw *w;
    size_t simsize;
    if (!c || !c->model || !c->model->base || c->max_packet < 48 || c->max_packet > MBC_BS_MAX_PACKET ||
        c->rot_shift > 15 || c->trans_shift > 15 || c->scale_shift > 15)
        return NULL;
    w = calloc(1, sizeof(*w));
    if (!w)
        return NULL;
    w->cfg = *c;
    w->out = out;
    w->user = user;
    simsize = mbc_anim_size(c->model->vertex_count, c->model->triangle_count);
    w->sim = simsize ? malloc(simsize) : NULL;
    if (make_session(w) != MBC_OK || !w->sim || mbc_anim_init(w->sim, simsize, c->model, c->fps) != MBC_OK) {
        free(w->sim);
        free(w);
        return NULL;
    }
    bs_limits_init(&w->lim, c->model, &w->sess);
    return w;
}

void mbc_bsw_free(mbc_bsw *w)
{
    if (!w)
        return;
    wr_pieces_free(w);
    free(w->sim);
    free(w);
}

void mbc_bsw_get_stats(const mbc_bsw *w, mbc_bsw_stats *s)
{
    *s = w->stats;
}

/* ---- packets ------------------------------------------------------------ */

int wr_encode_seg(mbc_bsw *w, const wseg *s)
{
    bs_io *io = &w->st.io.io;
    bs_coder *c = &w->st.coder;
    wseg x = *s;
    uint32_t t = s->type;
    bs_seg_type(io, c, &t);
    switch (s->type) {
    case BS_SEG_AU: return bs_seg_au(io, c, &w->lim, &x.u.face);
    case BS_SEG_FEP: return bs_seg_fep(io, c, &w->lim, &x.u.face);
    case BS_SEG_MOTION: return bs_seg_motion(io, c, &w->lim, &x.u.motion);
    case BS_SEG_REFRESH: return bs_seg_refresh(io, c, &w->lim, &x.u.refresh);
    case BS_SEG_SHAPE: return wr_encode_shape_piece(w, &w->st, s->u.piece);
    case BS_SEG_TEXTURE: return wr_encode_tex_piece(w, &w->st, s->u.piece);
    default: return MBC_EINVAL;
    }
}

static size_t closed_size_of(const pkt_state *st, size_t head)
{
    pkt_state c = *st;
    uint32_t end = BS_SEG_END;
    size_t n;
    bs_seg_type(&c.io.io, &c.coder, &end);
    n = mbc_re_finish(&c.io.re);
    return n == (size_t)-1 ? (size_t)-1 : head + n + MBC_BS_CRC_SIZE;
}

size_t wr_closed_size(const mbc_bsw *w)
{
    return closed_size_of(&w->st, w->head);
}

void wr_scratch_open(const mbc_bsw *w, pkt_state *st, uint8_t *buf, size_t cap)
{
    bs_reio_init(&st->io, buf, cap);
    bs_coder_init(&st->coder, 0, &w->lim);
    st->segments = st->controls = 0;
}

static void pkt_open(mbc_bsw *w, uint32_t tick, int key)
{
    w->open = 1;
    w->key = key;
    w->tick = tick;
    w->head = MBC_BS_PACKET_HEADER + (key ? MBC_BS_SESSION_SIZE : 0);
    /* up to 4 flush bytes are written and then dropped: the encoder may use
     * them; the packet size is checked on the finished length */
    bs_reio_init(&w->st.io, w->buf + w->head, w->cfg.max_packet - w->head - MBC_BS_CRC_SIZE + 4);
    bs_coder_init(&w->st.coder, tick, &w->lim);
    w->st.segments = w->st.controls = 0;
}

static void sim_step_to(mbc_bsw *w, uint32_t tick);
static void sim_push_face(mbc_bsw *w, const mbc_face_event *e);
static void sim_push_motion(mbc_bsw *w, const mbc_motion_event *e);

/* The receiver model takes the packet as a receiver does (docs/bitstream.md
 * §4): after frame T - 1, its REFRESH first, then its events. */
static void sim_feed_packet(mbc_bsw *w)
{
    uint32_t i;
    sim_step_to(w, w->tick);
    if (w->rx_refresh)
        (void)mbc_anim_set_state(w->sim, &w->rx_state, w->rx_first, w->rx_n, w->rx_first == 0);
    w->rx_refresh = 0;
    for (i = 0; i < w->n_face; i++)
        sim_push_face(w, &w->rx_face[i]);
    for (i = 0; i < w->n_motion; i++)
        sim_push_motion(w, &w->rx_motion[i]);
    w->n_face = w->n_motion = 0;
}

static int pkt_close(mbc_bsw *w)
{
    uint32_t end = BS_SEG_END;
    size_t n, len;
    bs_seg_type(&w->st.io.io, &w->st.coder, &end);
    n = mbc_re_finish(&w->st.io.re);
    w->open = 0;
    if (n == (size_t)-1)
        return MBC_ELIMIT;      /* cannot happen: every segment was size-checked */
    len = w->head + n + MBC_BS_CRC_SIZE;
    w->buf[0] = (uint8_t)(BS_MAGIC_NIBBLE | MBC_BS_VERSION_MAJOR);
    w->buf[1] = (uint8_t)(w->key ? BS_FLAG_SESSION : 0);
    put16(w->buf + 2, (uint32_t)len);
    put16(w->buf + 4, w->seq);
    w->buf[6] = (uint8_t)w->tick;
    w->buf[7] = (uint8_t)(w->tick >> 8);
    w->buf[8] = (uint8_t)(w->tick >> 16);
    if (w->key)
        memcpy(w->buf + MBC_BS_PACKET_HEADER, w->session_raw, MBC_BS_SESSION_SIZE);
    put16(w->buf + len - 2, mbc_bs_crc16(w->buf, len - 2));
    w->seq++;
    w->stats.packets++;
    w->stats.bytes += (uint32_t)len;
    w->stats.overhead_bytes += (uint32_t)(w->head + MBC_BS_CRC_SIZE);
    if (w->out)
        w->out(w->user, w->buf, len);
    sim_feed_packet(w);
    return MBC_OK;
}

/* Encode s into the open packet if it fits: 0 done, 1 does not fit, < 0 error. */
static int try_seg(mbc_bsw *w, const wseg *s)
{
    pkt_state snap = w->st;
    int rc = wr_encode_seg(w, s);
    size_t n;
    if (rc < 0) {
        w->st = snap;
        return rc;
    }
    n = wr_closed_size(w);
    if (n == (size_t)-1 || n > w->cfg.max_packet || w->st.segments + 1 > MBC_BS_MAX_SEGMENTS ||
        w->st.controls > MBC_BS_MAX_CONTROLS) {
        w->st = snap;
        return 1;
    }
    w->st.segments++;
    return 0;
}

/* Fill the room left in the open packet with pieces not sent yet. */
static void fill_pieces(mbc_bsw *w)
{
    wseg s;
    int kind;
    while ((kind = wr_next_piece(w, 0, &s.u.piece)) != 0) {
        s.type = kind == 1 ? BS_SEG_SHAPE : BS_SEG_TEXTURE;
        if (try_seg(w, &s) != 0)
            return;
        wr_piece_sent(w, kind, s.u.piece);
    }
}

static int close_filled(mbc_bsw *w)
{
    if (!w->open)
        return MBC_OK;
    fill_pieces(w);
    return pkt_close(w);
}

int mbc_bsw_flush(mbc_bsw *w)
{
    return w ? close_filled(w) : MBC_EINVAL;
}

/* ---- refresh points ---------------------------------------------------- */

/* Step the receiver model to where a receiver takes packet `tick`: frame
 * tick - 1 computed (frame 0, the rest state, for tick 0). */
static void sim_step_to(mbc_bsw *w, uint32_t tick)
{
    while (mbc_anim_frame(w->sim) + 1u < tick)
        mbc_anim_step(w->sim);
}

static uint32_t frames_left(uint32_t finish, uint32_t frame)
{
    uint32_t left = finish > frame ? finish - frame : 0;
    return left < BS_MAX_LEFT ? left : BS_MAX_LEFT;
}

/* The receiver model's state as a REFRESH segment (quantised). */
static void refresh_seg(mbc_bsw *w, uint32_t tick, wseg *s)
{
    int32_t step = bs_au_step_q16(&w->sess);
    mbc_anim_state st;
    uint32_t i, frame = mbc_anim_frame(w->sim);
    mbc_anim_get_state(w->sim, &st);
    memset(s, 0, sizeof(*s));
    s->type = BS_SEG_REFRESH;
    s->u.refresh.tick = tick;
    for (i = 0; i < w->lim.au_count; i++) {
        s->u.refresh.au[i] = (int32_t)bs_round_div(st.au_q16[i], step);
        s->u.refresh.au_dst[i] = (int32_t)bs_round_div(st.au_dst_q16[i], step);
        s->u.refresh.au_left[i] = frames_left(st.au_finish[i], frame);
    }
    for (i = 0; i < BS_CHANNELS; i++) {
        int32_t cs = bs_channel_step(&w->sess, i);
        int64_t q = bs_round_div(bs_pose_get(&st.pose, i), cs);
        int64_t to = bs_round_div(bs_pose_get(&st.pose_to, i), cs);
        s->u.refresh.pose[i] = (int32_t)(i == 6 && q < 1 ? 1 : q);
        s->u.refresh.pose_to[i] = (int32_t)(i == 6 && to < 1 ? 1 : to);
        s->u.refresh.pose_left[i] = frames_left(st.pose_finish[i], frame);
    }
    s->u.refresh.resting = st.resting;
    s->u.refresh.busy_left = frames_left(st.face_busy_until, frame);
    s->u.refresh.shape_gen = w->have_shape ? w->shape_gen : 0;
    s->u.refresh.shape_pieces = w->have_shape ? w->shape_count : 0;
    s->u.refresh.tex_gen = w->have_tex ? w->tex_gen : 0;
    s->u.refresh.tex_pieces = w->have_tex ? (w->tex_first_done ? w->tex_total : w->tex_next) : 0;
}

/* The largest part of refresh s starting at AU `first` that fits the open
 * packet and is worth sending (some AUs, or all that is left): 0 (encoded),
 * 1 (none: the packet is as it was), < 0 error. */
static int try_refresh_part(mbc_bsw *w, wseg *s, uint32_t first)
{
    pkt_state snap = w->st;
    int rc;
    s->u.refresh.au_first = first;
    s->u.refresh.au_n = w->lim.au_count - first;
    while ((rc = try_seg(w, s)) == 1 && s->u.refresh.au_n > 0)
        s->u.refresh.au_n--;
    if (rc == 0 && s->u.refresh.au_n == 0 && first < w->lim.au_count) {
        w->st = snap;
        rc = 1;
    }
    return rc;
}

/* Open a packet at tick, as a refresh point when one is due: the session
 * header and a REFRESH, split into parts over as many packets of that tick
 * as it needs (the part with the pose first). */
static int open_at(mbc_bsw *w, uint32_t tick)
{
    uint32_t period = bs_ms_to_ticks(w->cfg.refresh_ms, w->cfg.fps), first = 0, packets = 0;
    wseg s;
    int rc;
    if (w->refreshed && (period == 0 || tick - w->last_refresh_tick < period)) {
        pkt_open(w, tick, 0);
        return MBC_OK;
    }
    sim_step_to(w, tick);
    refresh_seg(w, tick, &s);
    /* the receiver model applies each part as receivers will */
    s.u.refresh.au_first = 0;
    s.u.refresh.au_n = w->lim.au_count;
    TRY(bs_deq_refresh(&w->sess, &s.u.refresh, &w->rx_state));
    pkt_open(w, tick, 1);
    for (;;) {
        rc = try_refresh_part(w, &s, first);
        if (rc < 0)
            return rc;
        if (rc == 1) {
            if ((w->st.segments == 0 && !w->key) || ++packets > MBC_MODEL_MAX_AUS + 2)
                return MBC_ELIMIT;          /* an empty packet cannot hold a part */
            TRY(pkt_close(w));
            pkt_open(w, tick, 0);
            continue;
        }
        w->rx_refresh = 1;
        w->rx_first = s.u.refresh.au_first;
        w->rx_n = s.u.refresh.au_n;
        first += s.u.refresh.au_n;
        if (first >= w->lim.au_count)
            break;
        TRY(pkt_close(w));
        pkt_open(w, tick, 0);
    }
    w->refreshed = 1;
    w->last_refresh_tick = tick;
    w->stats.refreshes++;
    return MBC_OK;
}

/* Add a timed segment: into the open packet, or a new one. */
static int add_timed(mbc_bsw *w, const wseg *s, uint32_t tick)
{
    uint32_t span = bs_ms_to_ticks(w->cfg.max_span_ms, w->cfg.fps);
    int rc, attempt;
    int face = s->type == BS_SEG_AU || s->type == BS_SEG_FEP;
    if (w->open && (tick - w->tick > span || (face ? w->n_face : w->n_motion) >= WR_MAX_PER_PACKET))
        TRY(close_filled(w));
    /* the open packet, else a new one (which may be a refresh point with
     * little room left), else a new plain one */
    for (attempt = 0; attempt < 3; attempt++) {
        if (!w->open)
            TRY(open_at(w, tick));
        rc = try_seg(w, s);
        if (rc != 1)
            return rc;
        if (w->st.segments == 0 && !w->key)
            break;
        TRY(pkt_close(w));
    }
    return MBC_ELIMIT;           /* larger than an empty packet */
}

static int check_order(mbc_bsw *w, uint32_t tick)
{
    if (w->have_last && tick < w->last_tick)
        return MBC_EVALUE;
    if (tick > 0xFFFFFFu)
        return MBC_ELIMIT;       /* the packet clock is 24 bits */
    return MBC_OK;
}

static void sim_push_face(mbc_bsw *w, const mbc_face_event *e)
{
    int tries;
    for (tries = 0; tries < 64 && mbc_anim_push_face(w->sim, e) == MBC_ESMALL; tries++)
        mbc_anim_step(w->sim);
}

static void sim_push_motion(mbc_bsw *w, const mbc_motion_event *e)
{
    int tries;
    for (tries = 0; tries < 64 && mbc_anim_push_motion(w->sim, e) == MBC_ESMALL; tries++)
        mbc_anim_step(w->sim);
}

int mbc_bsw_face(mbc_bsw *w, const mbc_face_event *e)
{
    uint32_t fps;
    int32_t step;
    mbc_q16_t v;
    mbc_face_event rx;
    wseg s;
    if (!w || !e || e->kind > MBC_FACE_FEP)
        return MBC_EINVAL;
    fps = w->cfg.fps;
    step = bs_au_step_q16(&w->sess);
    memset(&s, 0, sizeof(s));
    s.type = e->kind == MBC_FACE_AU ? BS_SEG_AU : BS_SEG_FEP;
    s.u.face.tick = bs_ms_to_ticks(e->start_ms, fps);
    s.u.face.dur = bs_ms_to_ticks(e->duration_ms, fps);
    s.u.face.hold = bs_ms_to_ticks(e->hold_ms, fps);
    s.u.face.index = e->index;
    TRY(check_order(w, s.u.face.tick));
    v = e->value_q16;
    if (e->kind == MBC_FACE_AU) {
        mbc_au_info au;
        if (e->index >= w->lim.au_count)
            return MBC_EINDEX;
        mbc_model_au(w->cfg.model, e->index, &au);   /* the receiver clamps the same way */
        v = mbc_clamp32(v, au.min_pct * MBC_Q16_ONE, au.max_pct * MBC_Q16_ONE);
    } else {
        if (e->index >= w->lim.fep_count)
            return MBC_EINDEX;
        v = mbc_clamp32(v, 0, 100 * MBC_Q16_ONE);
    }
    s.u.face.q = (int32_t)bs_round_div(v, step);
    if (s.u.face.dur > BS_UINT_MAX || s.u.face.hold > BS_UINT_MAX)
        return MBC_EVALUE;
    TRY(add_timed(w, &s, s.u.face.tick));
    w->have_last = 1;
    w->last_tick = s.u.face.tick;
    w->stats.events++;
    /* what every receiver now has */
    rx = *e;
    rx.start_ms = bs_ticks_to_ms(s.u.face.tick, fps);
    rx.duration_ms = bs_ticks_to_ms(s.u.face.dur, fps);
    rx.hold_ms = bs_ticks_to_ms(s.u.face.hold, fps);
    if (e->kind == MBC_FACE_AU)
        (void)bs_deq_au(&w->sess, s.u.face.q, &rx.value_q16);
    else
        (void)bs_deq_fep(&w->sess, s.u.face.q, &rx.value_q16);
    w->rx_face[w->n_face++] = rx;
    return MBC_OK;
}

int mbc_bsw_motion(mbc_bsw *w, const mbc_motion_event *e)
{
    uint32_t fps, c;
    mbc_motion_event rx;
    wseg s;
    if (!w || !e || (e->mask & ~31u))
        return MBC_EINVAL;
    fps = w->cfg.fps;
    memset(&s, 0, sizeof(s));
    s.type = BS_SEG_MOTION;
    s.u.motion.tick = bs_ms_to_ticks(e->start_ms, fps);
    s.u.motion.dur = bs_ms_to_ticks(e->duration_ms, fps);
    s.u.motion.mask = e->mask;
    TRY(check_order(w, s.u.motion.tick));
    if (s.u.motion.dur > BS_UINT_MAX)
        return MBC_EVALUE;
    rx = *e;
    mbc_pose_identity(&rx.from);
    mbc_pose_identity(&rx.to);
    for (c = 0; c < BS_CHANNELS; c++) {
        int32_t step = bs_channel_step(&w->sess, c), v;
        if (!(e->mask & bs_channel_bit(c)))
            continue;
        s.u.motion.from[c] = (int32_t)bs_round_div(bs_pose_get(&e->from, c), step);
        s.u.motion.to[c] = (int32_t)bs_round_div(bs_pose_get(&e->to, c), step);
        TRY(bs_deq_channel(&w->sess, c, s.u.motion.from[c], &v));
        bs_pose_set(&rx.from, c, v);
        TRY(bs_deq_channel(&w->sess, c, s.u.motion.to[c], &v));
        bs_pose_set(&rx.to, c, v);
    }
    TRY(add_timed(w, &s, s.u.motion.tick));
    w->have_last = 1;
    w->last_tick = s.u.motion.tick;
    w->stats.events++;
    rx.start_ms = bs_ticks_to_ms(s.u.motion.tick, fps);
    rx.duration_ms = bs_ticks_to_ms(s.u.motion.dur, fps);
    w->rx_motion[w->n_motion++] = rx;
    return MBC_OK;
}

int mbc_bsw_send_pieces(mbc_bsw *w, uint32_t now_ms, uint32_t max_packets)
{
    uint32_t tick, n, total;
    wseg s;
    int kind, rc;
    if (!w)
        return MBC_EINVAL;
    tick = bs_ms_to_ticks(now_ms, w->cfg.fps);
    if (w->have_last && tick < w->last_tick)
        tick = w->last_tick;
    TRY(close_filled(w));
    total = (w->have_shape ? w->shape_count : 0) + (w->have_tex ? w->tex_total : 0);
    for (n = 0; n < max_packets; n++) {
        uint32_t in_packet = 0;
        if (wr_next_piece(w, w->cfg.carousel, &s.u.piece) == 0)
            break;
        TRY(open_at(w, tick));
        /* fill the packet, but never with the same piece twice */
        while (in_packet < total && (kind = wr_next_piece(w, w->cfg.carousel, &s.u.piece)) != 0) {
            s.type = kind == 1 ? BS_SEG_SHAPE : BS_SEG_TEXTURE;
            rc = try_seg(w, &s);
            if (rc < 0)
                return rc;
            if (rc == 1)
                break;
            wr_piece_sent(w, kind, s.u.piece);
            in_packet++;
        }
        if (w->st.segments == 0 && !w->key) {
            w->open = 0;
            return MBC_ELIMIT;   /* a piece larger than a packet: cannot happen */
        }
        TRY(pkt_close(w));
    }
    return (int)n;
}
