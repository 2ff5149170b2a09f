/* Segment syntax shared by parser and writer: see bs_syntax.h and
 * docs/bitstream.md "Segments" (the order of elements here is normative). */
#include <string.h>

#include "bs_syntax.h"
#include "mbc/error.h"

#define TRY(x) do { int rc_ = (x); if (rc_ < 0) return rc_; } while (0)

/* bs_ctx holds bit models only (bs_syntax.h; size 4, alignment 2: no
 * padding anywhere), so its bytes are those of one initial model over and
 * over: written as such (memcpy, defined for any object). The check below
 * catches a member of another size, not one of the same size. */
typedef char bs_ctx_is_models_[sizeof(bs_ctx) % sizeof(mbc_bitmodel) == 0 ? 1 : -1];

void bs_coder_init(bs_coder *c, uint32_t packet_tick, const bs_limits *lim)
{
    mbc_bitmodel m0;
    size_t i;
    mbc_bitmodel_init(&m0);
    for (i = 0; i < sizeof(bs_ctx); i += sizeof m0)
        memcpy((unsigned char *)&c->ctx + i, &m0, sizeof m0);
    c->pred.tick = packet_tick;
    c->pred.dur = 0;
    c->pred.last_au = -1;
    c->pred.fep_q = lim->fep_full_q;
    for (i = 0; i < MBC_MODEL_MAX_AUS; i++) {
        c->pred.au_q[i] = 0;
        c->pred.au_seen[i] = 0;
    }
    for (i = 0; i < BS_CHANNELS; i++) {
        c->pred.m_to[i] = 0;
        c->pred.m_seen[i] = 0;
    }
    c->pred.shape_vertex = -1;
    c->pred.rf_left = 0;
}

int bs_seg_type(bs_io *io, bs_coder *c, uint32_t *type)
{
    bs_tree(io, c->ctx.type, 3, type);
    return *type >= BS_SEG_TYPES ? MBC_EUNSUPPORTED : MBC_OK;
}

/* Start time: ticks after the previous timed segment (events in a packet
 * come in non-decreasing start order). */
static int code_time(bs_io *io, bs_coder *c, uint32_t *tick)
{
    uint32_t dt = 0;
    if (BS_ENCODING(io)) {
        if (*tick < c->pred.tick)
            return MBC_EVALUE;
        dt = *tick - c->pred.tick;
    }
    TRY(bs_uint(io, &c->ctx.dt, &dt));
    if (!BS_ENCODING(io)) {
        if (dt > BS_MAX_TICK - c->pred.tick)
            return MBC_EVALUE;
        *tick = c->pred.tick + dt;
    }
    c->pred.tick = *tick;
    return MBC_OK;
}

/* Duration: a flag "same as the previous event's", else the value. */
static int code_duration(bs_io *io, bs_coder *c, uint32_t *dur)
{
    int same = BS_BIT(io, &c->ctx.same_dur, BS_ENCODING(io) && *dur == c->pred.dur);
    if (same)
        *dur = c->pred.dur;
    else
        TRY(bs_uint(io, &c->ctx.dur, dur));
    c->pred.dur = *dur;
    return MBC_OK;
}

int bs_seg_au(bs_io *io, bs_coder *c, const bs_limits *lim, bs_face_q *e)
{
    int32_t gap = 0, pred, r = 0;
    uint32_t i;
    TRY(code_time(io, c, &e->tick));
    /* AU index relative to the one after the previous AU event: a tracker
     * sends the AUs of one instant in ascending order, so gap is mostly 0. */
    if (BS_ENCODING(io)) {
        if (e->index >= lim->au_count)
            return MBC_EINDEX;
        gap = (int32_t)e->index - (c->pred.last_au + 1);
    }
    TRY(bs_sint(io, &c->ctx.au_gap, &gap));
    if (!BS_ENCODING(io)) {
        int32_t idx = c->pred.last_au + 1 + gap;
        if (idx < 0 || (uint32_t)idx >= lim->au_count)
            return MBC_EINDEX;
        e->index = (uint32_t)idx;
    }
    i = e->index;
    /* Value: predicted by this AU's previous value in the packet, or by
     * its stationary value; the two cases have their own models. */
    pred = c->pred.au_seen[i] ? c->pred.au_q[i] : lim->au_stat_q[i];
    if (BS_ENCODING(io))
        r = e->q - pred;
    TRY(bs_sint(io, c->pred.au_seen[i] ? &c->ctx.au_next : &c->ctx.au_first, &r));
    e->q = pred + r;
    c->pred.au_q[i] = e->q;
    c->pred.au_seen[i] = 1;
    c->pred.last_au = (int32_t)i;
    TRY(code_duration(io, c, &e->dur));
    return bs_uint(io, &c->ctx.hold, &e->hold);
}

int bs_seg_fep(bs_io *io, bs_coder *c, const bs_limits *lim, bs_face_q *e)
{
    int32_t r = 0;
    TRY(code_time(io, c, &e->tick));
    if (BS_ENCODING(io) && e->index >= lim->fep_count)
        return MBC_EINDEX;
    TRY(bs_uint(io, &c->ctx.fep_idx, &e->index));
    if (e->index >= lim->fep_count)
        return MBC_EINDEX;
    if (BS_ENCODING(io))
        r = e->q - c->pred.fep_q;
    TRY(bs_sint(io, &c->ctx.fep_val, &r));
    e->q = c->pred.fep_q + r;
    c->pred.fep_q = e->q;
    TRY(code_duration(io, c, &e->dur));
    return bs_uint(io, &c->ctx.hold, &e->hold);
}

int bs_seg_motion(bs_io *io, bs_coder *c, const bs_limits *lim, bs_motion_q *e)
{
    uint32_t mask = 0, i;
    TRY(code_time(io, c, &e->tick));
    for (i = 0; i < 5; i++)
        mask |= (uint32_t)BS_BIT(io, &c->ctx.mask[i], (int)((e->mask >> i) & 1u)) << i;
    e->mask = mask;
    for (i = 0; i < BS_CHANNELS; i++) {
        unsigned g = bs_channel_group(i);
        int32_t r = 0, d = 0;
        int same = 0;
        if (!(mask & bs_channel_bit(i))) {
            e->from[i] = e->to[i] = lim->neutral_q[i];
            continue;
        }
        /* "from" usually continues where this channel's previous event went. */
        if (c->pred.m_seen[i])
            same = BS_BIT(io, &c->ctx.from_same[g], BS_ENCODING(io) && e->from[i] == c->pred.m_to[i]);
        if (same) {
            e->from[i] = c->pred.m_to[i];
        } else {
            if (BS_ENCODING(io))
                r = e->from[i] - lim->neutral_q[i];
            TRY(bs_sint(io, &c->ctx.m_abs[g], &r));
            e->from[i] = lim->neutral_q[i] + r;
        }
        if (BS_ENCODING(io))
            d = e->to[i] - e->from[i];
        TRY(bs_sint(io, &c->ctx.m_delta[g], &d));
        e->to[i] = e->from[i] + d;
        c->pred.m_to[i] = e->to[i];
        c->pred.m_seen[i] = 1;
    }
    return code_duration(io, c, &e->dur);
}

/* A transition still running at a refresh point: a flag, then where it goes
 * (relative to the value now) and in how many frames (1 ..); AUs moved by
 * one FEP share their finish, so an AU may say "as the previous one". */
static int code_moving(bs_io *io, mbc_bitmodel *flag, bs_sctx *to_ctx, bs_coder *c, uint32_t *prev_left,
                       int32_t now, int32_t *to, uint32_t *left)
{
    uint32_t left_m1 = BS_ENCODING(io) && *left ? *left - 1 : 0;
    int32_t d = BS_ENCODING(io) ? *to - now : 0;
    if (!BS_BIT(io, flag, BS_ENCODING(io) && *left > 0)) {
        *to = now;
        *left = 0;
        return MBC_OK;
    }
    TRY(bs_sint(io, to_ctx, &d));
    if (!prev_left || !*prev_left ||
        !BS_BIT(io, &c->ctx.rf_same_left, BS_ENCODING(io) && *left == *prev_left)) {
        TRY(bs_uint(io, &c->ctx.rf_left, &left_m1));
        if (left_m1 >= BS_MAX_LEFT)
            return MBC_EVALUE;
    } else {
        left_m1 = *prev_left - 1;
    }
    *to = now + d;
    *left = left_m1 + 1;
    if (prev_left)
        *prev_left = *left;
    return MBC_OK;
}

int bs_seg_refresh(bs_io *io, bs_coder *c, const bs_limits *lim, bs_refresh_q *r)
{
    uint32_t i;
    TRY(code_time(io, c, &r->tick));
    TRY(bs_uint(io, &c->ctx.misc, &r->au_first));
    TRY(bs_uint(io, &c->ctx.misc, &r->au_n));
    if (r->au_first > lim->au_count || r->au_n > lim->au_count - r->au_first)
        return MBC_ECOUNT;
    c->pred.rf_left = 0;
    for (i = r->au_first; i < r->au_first + r->au_n; i++) {
        int32_t d = BS_ENCODING(io) ? r->au[i] - lim->au_stat_q[i] : 0;
        TRY(bs_sint(io, &c->ctx.rf_au, &d));
        r->au[i] = lim->au_stat_q[i] + d;
        TRY(code_moving(io, &c->ctx.rf_moving, &c->ctx.rf_dst, c, &c->pred.rf_left, r->au[i], &r->au_dst[i],
                        &r->au_left[i]));
    }
    if (r->au_first != 0)
        return MBC_OK;
    for (i = 0; i < BS_CHANNELS; i++) {
        unsigned g = bs_channel_group(i);
        int32_t d = BS_ENCODING(io) ? r->pose[i] - lim->neutral_q[i] : 0;
        TRY(bs_sint(io, &c->ctx.rf_pose[g], &d));
        r->pose[i] = lim->neutral_q[i] + d;
        TRY(code_moving(io, &c->ctx.rf_pmoving[g], &c->ctx.rf_to[g], c, NULL, r->pose[i], &r->pose_to[i],
                        &r->pose_left[i]));
    }
    r->resting = (uint32_t)BS_BIT(io, &c->ctx.rf_resting, BS_ENCODING(io) && r->resting);
    TRY(bs_uint(io, &c->ctx.rf_left, &r->busy_left));
    if (r->busy_left > BS_MAX_LEFT)
        return MBC_EVALUE;
    bs_rawbits(io, &r->shape_gen, 8);
    TRY(bs_uint(io, &c->ctx.misc, &r->shape_pieces));
    bs_rawbits(io, &r->tex_gen, 8);
    TRY(bs_uint(io, &c->ctx.misc, &r->tex_pieces));
    if (r->shape_pieces > MBC_BS_MAX_SHAPE_PIECES || r->tex_pieces > lim->tex_pieces)
        return MBC_ECOUNT;
    return MBC_OK;
}

int bs_seg_shape(bs_io *io, bs_coder *c, const bs_limits *lim, bs_shape_q *s)
{
    uint32_t count_m1 = s->count - 1, ctrl_m1 = s->controls - 1;
    if (BS_ENCODING(io) && (s->count < 1 || s->count > MBC_BS_MAX_SHAPE_PIECES || s->controls < 1 ||
                         s->controls > lim->vertex_count))
        return MBC_ECOUNT;
    bs_rawbits(io, &s->gen, 8);
    TRY(bs_uint(io, &c->ctx.misc, &count_m1));
    if (count_m1 >= MBC_BS_MAX_SHAPE_PIECES)
        return MBC_ECOUNT;
    s->count = count_m1 + 1;
    TRY(bs_uint(io, &c->ctx.misc, &s->piece));
    if (s->piece >= s->count)
        return MBC_EINDEX;
    bs_rawbits(io, &s->iterations, 8);
    bs_rawbits(io, &s->shift, 4);
    TRY(bs_uint(io, &c->ctx.misc, &ctrl_m1));
    if (ctrl_m1 >= lim->vertex_count)
        return MBC_ECOUNT;
    s->controls = ctrl_m1 + 1;
    c->pred.shape_vertex = -1;
    return MBC_OK;
}

int bs_shape_ctrl(bs_io *io, bs_coder *c, const bs_limits *lim, uint32_t *vertex, int32_t d[3])
{
    uint32_t gap = 0, k;
    uint32_t next = (uint32_t)(c->pred.shape_vertex + 1);
    if (BS_ENCODING(io)) {
        if (*vertex < next || *vertex >= lim->vertex_count)
            return MBC_EINDEX;
        gap = *vertex - next;
    }
    TRY(bs_uint(io, &c->ctx.vgap, &gap));
    if (gap >= lim->vertex_count - next)   /* next < vertex_count: checked below */
        return MBC_EINDEX;
    *vertex = next + gap;
    c->pred.shape_vertex = (int32_t)*vertex;
    for (k = 0; k < 3; k++)
        TRY(bs_sint(io, &c->ctx.disp, &d[k]));
    return MBC_OK;
}

int bs_seg_texture(bs_io *io, bs_coder *c, const bs_limits *lim, bs_tex_q *t)
{
    if (lim->tex_pieces == 0)
        return MBC_ESTATE;
    bs_rawbits(io, &t->gen, 8);
    if (BS_ENCODING(io) && t->piece >= lim->tex_pieces)
        return MBC_EINDEX;
    TRY(bs_uint(io, &c->ctx.misc, &t->piece));
    if (t->piece >= lim->tex_pieces)
        return MBC_EINDEX;
    bs_rawbits(io, &t->step_y, 6);
    bs_rawbits(io, &t->step_c, 6);
    return t->step_y == 0 || t->step_c == 0 ? MBC_EVALUE : MBC_OK;
}

int bs_tex_sample(bs_io *io, bs_coder *c, unsigned layer, int32_t q[3])
{
    unsigned k;
    for (k = 0; k < 3; k++) {
        TRY(bs_sint(io, &c->ctx.tex[layer > 0][k], &q[k]));
        if (q[k] > 510 || q[k] < -510)
            return MBC_EVALUE;
    }
    return MBC_OK;
}
