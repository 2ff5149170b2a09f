/* Bitstream parser: session and sequence state, and the two passes over a
 * packet's payload (docs/bitstream.md "Receiver behaviour"): pass 1
 * decodes and checks everything and changes nothing; only when it succeeds
 * does pass 2 decode again, emit the items and write texture / shape data.
 * Decoding is deterministic, so pass 2 sees exactly what pass 1 checked. */
#include <stddef.h>
#include <string.h>

#include "mbc/bitstream.h"
#include "mbc/error.h"
#include "bs_quant.h"
#include "bs_syntax.h"
#include "bs_texture.h"
#include "packet.h"

#define PARSER_MAGIC 0x4D425350u   /* "MBSP": set by init */
#define TRY(x) do { int rc_ = (x); if (rc_ < 0) return rc_; } while (0)

struct mbc_bs_parser {
    uint32_t magic;
    mbc_model model;
    uint8_t have_session, have_seq;
    uint16_t last_seq;
    uint8_t session_raw[MBC_BS_SESSION_SIZE];
    mbc_bs_session sess;
    bs_limits lim;
    /* what the sink holds: model update and texture pieces */
    int16_t shape_gen, tex_gen;         /* -1: nothing yet */
    uint64_t shape_have;                /* bit per piece */
    uint32_t tex_count;
    uint32_t tex_cap;                   /* pieces tex_have can track (the block's size) */
    /* working memory of one packet (kept here, not on the stack) */
    mbc_bs_session pk_sess;
    bs_limits pk_lim;
    bs_coder coder;
    bs_rdio rdio;
    mbc_bs_item item;
    int32_t rec[16][3];
    uint8_t tex_have[];                 /* bit per texture piece (tex_cap), the block's tail */
};

#define PARSER_FIXED offsetof(mbc_bs_parser, tex_have)
#define TEX_HAVE_BYTES(p) (((p)->tex_cap + 7u) / 8u)

/* One run over a payload: with apply == 0 (pass 1) it only checks. */
typedef struct run_ctx {
    mbc_bs_parser *p;
    const mbc_bs_session *s;
    const bs_limits *lim;
    const mbc_bs_sink *sink;            /* NULL in pass 1 */
    uint32_t controls;                  /* shape controls so far (limit per packet) */
} run_ctx;

size_t mbc_bs_parser_size_tex(unsigned tex_width, unsigned tex_height)
{
    size_t pieces;
    if (tex_width > MBC_BS_TEX_MAX_W || tex_height > MBC_BS_TEX_MAX_H)
        return 0;
    pieces = bs_tex_piece_total(tex_width, tex_height);
    return (PARSER_FIXED + (pieces + 7u) / 8u + 3u) & ~(size_t)3u;
}

size_t mbc_bs_parser_size(void)
{
    return mbc_bs_parser_size_tex(MBC_BS_TEX_MAX_W, MBC_BS_TEX_MAX_H);
}

int mbc_bs_parser_init(mbc_bs_parser *p, size_t size, const mbc_model *m)
{
    size_t cap;
    if (!p || !m || !m->base)
        return MBC_EINVAL;
    if (size < mbc_bs_parser_size_tex(0, 0))
        return MBC_ESMALL;
    cap = (size - PARSER_FIXED) * 8u;
    memset(p, 0, PARSER_FIXED);
    p->tex_cap = (uint32_t)(cap < MBC_BS_TEX_MAX_PIECES ? cap : MBC_BS_TEX_MAX_PIECES);
    memset(p->tex_have, 0, TEX_HAVE_BYTES(p));
    p->magic = PARSER_MAGIC;
    p->model = *m;
    p->shape_gen = p->tex_gen = -1;
    return MBC_OK;
}

int mbc_bs_parser_session(const mbc_bs_parser *p, mbc_bs_session *s)
{
    if (!p || !s || p->magic != PARSER_MAGIC)
        return MBC_EINVAL;
    if (!p->have_session)
        return MBC_ESTATE;
    *s = p->sess;
    return MBC_OK;
}

uint32_t mbc_bs_parser_tex_pieces(const mbc_bs_parser *p)
{
    return p && p->magic == PARSER_MAGIC ? p->tex_count : 0;
}

static void emit(run_ctx *r, int kind, uint32_t tick)
{
    r->p->item.kind = kind;
    r->p->item.tick = tick;
    if (r->sink->emit)
        r->sink->emit(r->sink->user, &r->p->item);
}

/* The parser's item, cleared (no bytes of an earlier item), to fill in:
 * out of line, so that the fields are near a pointer (short stores). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static mbc_bs_item *new_item(mbc_bs_parser *p)
{
    memset(&p->item, 0, sizeof(p->item));
    return &p->item;
}

static int bit_get(const uint8_t *map, uint32_t i) { return (map[i >> 3] >> (i & 7u)) & 1; }
static void bit_set(uint8_t *map, uint32_t i) { map[i >> 3] = (uint8_t)(map[i >> 3] | (1u << (i & 7u))); }

static int do_face(run_ctx *r, int fep)
{
    bs_face_q e;
    mbc_face_event *f;
    mbc_q16_t v;
    TRY(fep ? bs_seg_fep(&r->p->rdio.io, &r->p->coder, r->lim, &e)
            : bs_seg_au(&r->p->rdio.io, &r->p->coder, r->lim, &e));
    TRY(fep ? bs_deq_fep(r->s, e.q, &v) : bs_deq_au(r->s, e.q, &v));
    if (!r->sink)
        return MBC_OK;
    f = &new_item(r->p)->u.face;
    f->start_ms = bs_ticks_to_ms(e.tick, r->s->fps);
    f->duration_ms = bs_ticks_to_ms(e.dur, r->s->fps);
    f->hold_ms = bs_ticks_to_ms(e.hold, r->s->fps);
    f->kind = fep ? MBC_FACE_FEP : MBC_FACE_AU;
    f->index = (uint16_t)e.index;
    f->value_q16 = v;
    emit(r, MBC_BS_FACE, e.tick);
    return MBC_OK;
}

static int do_motion(run_ctx *r)
{
    bs_motion_q e;
    mbc_motion_event *m;
    unsigned c;
    int32_t v;
    TRY(bs_seg_motion(&r->p->rdio.io, &r->p->coder, r->lim, &e));
    /* the item is scratch in pass 1 (checks only: not cleared) and filled in pass 2 */
    m = r->sink ? &new_item(r->p)->u.motion : &r->p->item.u.motion;
    mbc_pose_identity(&m->from);
    mbc_pose_identity(&m->to);
    for (c = 0; c < BS_CHANNELS; c++) {
        if (!(e.mask & bs_channel_bit(c)))
            continue;
        TRY(bs_deq_channel(r->s, c, e.from[c], &v));
        bs_pose_set(&m->from, c, v);
        TRY(bs_deq_channel(r->s, c, e.to[c], &v));
        bs_pose_set(&m->to, c, v);
    }
    if (!r->sink)
        return MBC_OK;
    m->start_ms = bs_ticks_to_ms(e.tick, r->s->fps);
    m->duration_ms = bs_ticks_to_ms(e.dur, r->s->fps);
    m->mask = e.mask;
    emit(r, MBC_BS_MOTION, e.tick);
    return MBC_OK;
}

static int do_refresh(run_ctx *r)
{
    bs_refresh_q q = { 0 };
    mbc_bs_refresh *f;
    TRY(bs_seg_refresh(&r->p->rdio.io, &r->p->coder, r->lim, &q));
    /* the item is scratch in pass 1 (checks only) and filled in pass 2 */
    f = &new_item(r->p)->u.refresh;
    TRY(bs_deq_refresh(r->s, &q, &f->state));
    if (!r->sink)
        return MBC_OK;
    f->au_first = (uint16_t)q.au_first;
    f->au_n = (uint16_t)q.au_n;
    f->has_pose = q.au_first == 0;
    if (q.au_first == 0) {                /* the part with the bookkeeping */
        f->shape_generation = (uint8_t)q.shape_gen;
        f->shape_pieces = (uint16_t)q.shape_pieces;
        f->tex_generation = (uint8_t)q.tex_gen;
        f->tex_pieces = (uint16_t)q.tex_pieces;
    }
    emit(r, MBC_BS_REFRESH, q.tick);
    return MBC_OK;
}

static int do_shape(run_ctx *r)
{
    mbc_bs_parser *p = r->p;
    bs_shape_q s;
    mbc_bs_shape_piece *f;
    uint32_t k, vertex, c;
    int apply;
    TRY(bs_seg_shape(&p->rdio.io, &p->coder, r->lim, &s));
    r->controls += s.controls;
    if (r->controls > MBC_BS_MAX_CONTROLS)
        return MBC_ELIMIT;
    apply = r->sink && r->sink->shape_ctrl_q && r->sink->shape_shift && r->sink->shape_mask;
    if (apply && (int32_t)s.gen != p->shape_gen) {
        /* a new model update replaces the old one */
        memset(r->sink->shape_mask, 0, (p->model.vertex_count + 7u) / 8u);
        p->shape_gen = (int16_t)s.gen;
        p->shape_have = 0;
    }
    for (c = 0; c < s.controls; c++) {
        int32_t d[3];
        TRY(bs_shape_ctrl(&p->rdio.io, &p->coder, r->lim, &vertex, d));
        for (k = 0; k < 3; k++) {
            int64_t x = (int64_t)d[k] * ((int64_t)1 << s.shift);
            if (d[k] > MBC_BS_SHAPE_Q_MAX || d[k] < -MBC_BS_SHAPE_Q_MAX ||
                x >= MBC_MODEL_MAX_COORD_Q16 || x <= -MBC_MODEL_MAX_COORD_Q16)
                return MBC_EVALUE;
        }
        if (apply) {   /* absolute values: a piece received twice changes nothing */
            uint8_t *sh = &r->sink->shape_shift[vertex >> 1];
            const unsigned at = 4u * (vertex & 1u);
            for (k = 0; k < 3; k++)
                r->sink->shape_ctrl_q[3u * vertex + k] = (int16_t)d[k];
            *sh = (uint8_t)((*sh & ~(15u << at)) | ((uint32_t)s.shift << at));
            bit_set(r->sink->shape_mask, vertex);
        }
    }
    if (!r->sink)
        return MBC_OK;
    if (apply)
        p->shape_have |= (uint64_t)1 << s.piece;
    f = &new_item(p)->u.shape;
    f->generation = (uint8_t)s.gen;
    f->iterations = (uint8_t)s.iterations;
    f->piece = (uint16_t)s.piece;
    f->count = (uint16_t)s.count;
    f->controls = (uint16_t)s.controls;
    f->applied = (uint8_t)apply;
    emit(r, MBC_BS_SHAPE, p->coder.pred.tick);
    return MBC_OK;
}

static int do_texture(run_ctx *r)
{
    mbc_bs_parser *p = r->p;
    const mbc_bs_sink *k = r->sink;
    bs_tex_q t;
    bs_tex_piece g;
    mbc_bs_texture_piece *f;
    unsigned s;
    int apply = 0;
    TRY(bs_seg_texture(&p->rdio.io, &p->coder, r->lim, &t));
    bs_tex_piece_geom(r->s->tex_width, r->s->tex_height, t.piece, &g);
    /* pieces are applied into a texture of the session's size whose pieces
     * this parser can track (else they are checked only) */
    if (k && k->texture && k->tex_width == r->s->tex_width && k->tex_height == r->s->tex_height &&
        r->lim->tex_pieces <= p->tex_cap) {
        if ((int32_t)t.gen != p->tex_gen) {
            memset(p->tex_have, 0, TEX_HAVE_BYTES(p));
            p->tex_gen = (int16_t)t.gen;
            p->tex_count = 0;
        }
        /* a piece refines its parent block: without the parent, or when
         * it is already there (carousel repeat), it must not be written */
        apply = !bit_get(p->tex_have, t.piece) && (g.layer == 0 || bit_get(p->tex_have, g.parent));
    }
    for (s = 0; s < 16; s++) {
        int32_t q[3], pred[3];
        TRY(bs_tex_sample(&p->rdio.io, &p->coder, g.layer, q));
        if (apply) {
            bs_tex_predict(&g, s, (const int32_t(*)[3])p->rec, k->texture, k->tex_width, pred);
            bs_tex_reconstruct(pred, q, (int32_t)t.step_y, (int32_t)t.step_c, p->rec[s]);
            bs_tex_put(&g, s, k->texture, k->tex_width, p->rec[s]);
        }
    }
    if (!k)
        return MBC_OK;
    if (apply) {
        bit_set(p->tex_have, t.piece);
        p->tex_count++;
    }
    f = &new_item(p)->u.texture;
    f->generation = (uint8_t)t.gen;
    f->layer = (uint8_t)g.layer;
    f->piece = (uint16_t)t.piece;
    f->x = (uint16_t)g.x;
    f->y = (uint16_t)g.y;
    f->size = (uint16_t)(4u * g.spacing);
    f->applied = (uint8_t)apply;
    emit(r, MBC_BS_TEXTURE, p->coder.pred.tick);
    return MBC_OK;
}

/* Decode the payload's segments up to END; returns the segment count. */
static int run_payload(run_ctx *r, const bs_packet *pk)
{
    mbc_bs_parser *p = r->p;
    uint32_t type, n = 0;
    bs_rdio_init(&p->rdio, pk->payload, pk->payload_len);
    bs_coder_init(&p->coder, pk->tick, r->lim);
    r->controls = 0;
    for (;;) {
        TRY(bs_seg_type(&p->rdio.io, &p->coder, &type));
        if (type == BS_SEG_END)
            break;
        if (++n > MBC_BS_MAX_SEGMENTS)
            return MBC_ELIMIT;
        switch (type) {
        case BS_SEG_AU: TRY(do_face(r, 0)); break;
        case BS_SEG_FEP: TRY(do_face(r, 1)); break;
        case BS_SEG_MOTION: TRY(do_motion(r)); break;
        case BS_SEG_REFRESH: TRY(do_refresh(r)); break;
        case BS_SEG_SHAPE: TRY(do_shape(r)); break;
        default: TRY(do_texture(r)); break;
        }
    }
    /* A conforming writer's payload is never read more than 4 bytes past
     * its end: more means the payload was cut short. */
    if (mbc_rd_overrun(&p->rdio.rd) > 4)
        return MBC_ETRUNC;
    return (int)n;
}

int mbc_bs_parse_packet(mbc_bs_parser *p, const uint8_t *data, size_t len, const mbc_bs_sink *sink)
{
    static const mbc_bs_sink no_sink = { 0, 0, 0, 0, 0, 0, 0, 0 };
    bs_packet pk;
    mbc_bs_packet_info *f;
    run_ctx r;
    int new_session = 0, rc;
    uint16_t lost = 0;
    if (!p || p->magic != PARSER_MAGIC || !data)
        return MBC_EINVAL;
    TRY(bs_packet_parse(data, len, &pk));
    if (pk.session) {
        TRY(bs_session_parse(pk.session, &p->pk_sess));
        if (p->pk_sess.model_id != p->model.model_id || p->pk_sess.model_crc != p->model.crc)
            return MBC_EMODEL;
        new_session = !p->have_session || memcmp(pk.session, p->session_raw, MBC_BS_SESSION_SIZE) != 0;
    } else if (!p->have_session) {
        return MBC_ESTATE;              /* wait for a packet with a session header */
    }
    if (!new_session) {
        p->pk_sess = p->sess;
        if (p->have_seq) {
            /* serial-number arithmetic on 16 bits */
            int32_t d = (int32_t)(uint16_t)(pk.seq - p->last_seq);
            if (d >= 32768)
                d -= 65536;
            if (d == 0)
                return MBC_EDUP;
            if (pk.session && d < -MBC_BS_RESTART_GAP)
                new_session = 1;        /* the same sender restarted (docs/bitstream.md §2) */
            else if (d < 0)
                return MBC_ESEQ;
            else
                lost = (uint16_t)(d - 1);
        }
    }
    bs_limits_init(&p->pk_lim, &p->model, &p->pk_sess);
    r.p = p;
    r.s = &p->pk_sess;
    r.lim = &p->pk_lim;
    r.sink = NULL;
    rc = run_payload(&r, &pk);          /* pass 1: check only */
    if (rc < 0)
        return rc;
    /* commit */
    if (new_session) {
        memcpy(p->session_raw, pk.session, MBC_BS_SESSION_SIZE);
        p->sess = p->pk_sess;
        p->have_session = 1;
        p->shape_gen = p->tex_gen = -1;
        p->shape_have = 0;
        p->tex_count = 0;
        memset(p->tex_have, 0, TEX_HAVE_BYTES(p));
    }
    p->lim = p->pk_lim;
    p->have_seq = 1;
    p->last_seq = pk.seq;
    /* pass 2: apply */
    r.sink = sink ? sink : &no_sink;
    f = &new_item(p)->u.packet;
    f->seq = pk.seq;
    f->lost = lost;
    f->tick = pk.tick;
    f->has_session = pk.session != NULL;
    f->new_session = (uint8_t)new_session;
    f->segments = (uint16_t)rc;
    emit(&r, MBC_BS_PACKET, pk.tick);
    if (pk.session) {
        new_item(p)->u.session = p->sess;
        emit(&r, MBC_BS_SESSION, pk.tick);
    }
    rc = run_payload(&r, &pk);
    return rc < 0 ? rc : MBC_OK;
}
