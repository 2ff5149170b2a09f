/* Writer side of the model update and texture pieces: splitting controls
 * into pieces that fit a packet, coding the texture pyramid with the same
 * prediction and reconstruction as the receiver (bs_texture.c) on a mirror
 * texture, and the order in which pieces go out. Host only. */
#include <stdlib.h>
#include <string.h>

#include "writer_internal.h"
#include "bs_texture.h"
#include "mbc/error.h"

#define TRY(x) do { int rc_ = (x); if (rc_ < 0) return rc_; } while (0)
#define SIZE_MARGIN 2   /* bytes: context state differs a little inside a busy packet */

void wr_pieces_free(mbc_bsw *w)
{
    free(w->shape_vertex);
    free(w->shape_q);
    free(w->tex);
    free(w->mirror);
    w->shape_vertex = NULL;
    w->shape_q = NULL;
    w->tex = NULL;
    w->mirror = NULL;
}

/* ---- model update -------------------------------------------------------- */

static int shape_body(mbc_bsw *w, pkt_state *st, uint32_t gen, uint32_t count, uint32_t piece,
                      uint32_t first, uint32_t n)
{
    bs_shape_q q;
    uint32_t i;
    q.gen = gen;
    q.count = count;
    q.piece = piece;
    q.iterations = w->shape_iter;
    q.shift = w->shape_shift;
    q.controls = n;
    TRY(bs_seg_shape(&st->io.io, &st->coder, &w->lim, &q));
    for (i = first; i < first + n; i++) {
        uint32_t v = w->shape_vertex[i];
        int32_t d[3];
        memcpy(d, w->shape_q[i], sizeof(d));
        TRY(bs_shape_ctrl(&st->io.io, &st->coder, &w->lim, &v, d));
    }
    st->controls += n;
    return MBC_OK;
}

int wr_encode_shape_piece(mbc_bsw *w, pkt_state *st, uint32_t piece)
{
    const shape_piece *p = &w->shape_pieces[piece];
    return shape_body(w, st, w->shape_gen, w->shape_count, piece, p->first, p->count);
}

/* Does a segment coded into a scratch packet fit a packet without session header? */
static int scratch_fits(const mbc_bsw *w, const pkt_state *st)
{
    pkt_state c = *st;
    uint32_t end = BS_SEG_END;
    size_t n;
    bs_seg_type(&c.io.io, &c.coder, &end);
    n = mbc_re_finish(&c.io.re);
    return n != (size_t)-1 && MBC_BS_PACKET_HEADER + n + MBC_BS_CRC_SIZE + SIZE_MARGIN <= w->cfg.max_packet;
}

/* Largest n such that controls [first, first + n) fit one packet. */
static uint32_t shape_fit(mbc_bsw *w, uint32_t first)
{
    static uint8_t buf[4 * MBC_BS_MAX_PACKET];
    uint32_t lo = 0, hi = w->shape_n - first, t = BS_SEG_SHAPE;
    if (hi > MBC_BS_MAX_CONTROLS)
        hi = MBC_BS_MAX_CONTROLS;
    /* binary search on the piece length; the header is sized for the worst
     * case (last of 64 pieces) */
    while (lo < hi) {
        uint32_t mid = (lo + hi + 1) / 2;
        pkt_state st;
        wr_scratch_open(w, &st, buf, sizeof(buf));
        bs_seg_type(&st.io.io, &st.coder, &t);
        if (shape_body(w, &st, 255, MBC_BS_MAX_SHAPE_PIECES, MBC_BS_MAX_SHAPE_PIECES - 1, first, mid) == MBC_OK &&
            scratch_fits(w, &st))
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

int mbc_bsw_set_shape(mbc_bsw *w, const uint16_t *vertex, const mbc_q16_t (*disp_q16)[3],
                      uint32_t n, uint32_t iterations, uint32_t shift)
{
    uint32_t i, k, first;
    if (!w || !vertex || !disp_q16 || n == 0 || iterations > 255 || shift > 15)
        return MBC_EINVAL;
    if (n > w->lim.vertex_count)
        return MBC_ECOUNT;
    for (i = 0; i < n; i++)
        if (vertex[i] >= w->lim.vertex_count || (i > 0 && vertex[i] <= vertex[i - 1]))
            return MBC_EINDEX;
    TRY(mbc_bsw_flush(w));       /* pieces of the old generation must not mix in */
    free(w->shape_vertex);
    free(w->shape_q);
    w->shape_vertex = malloc(n * sizeof(*w->shape_vertex));
    w->shape_q = malloc(n * sizeof(*w->shape_q));
    w->have_shape = 0;
    if (!w->shape_vertex || !w->shape_q)
        return MBC_ESMALL;
    for (i = 0; i < n; i++) {
        w->shape_vertex[i] = vertex[i];
        for (k = 0; k < 3; k++) {
            int64_t q = bs_round_div(disp_q16[i][k], (int64_t)1 << shift);
            if (q > MBC_BS_SHAPE_Q_MAX || q < -MBC_BS_SHAPE_Q_MAX ||
                q * ((int64_t)1 << shift) >= MBC_MODEL_MAX_COORD_Q16 ||
                q * ((int64_t)1 << shift) <= -MBC_MODEL_MAX_COORD_Q16)
                return MBC_EVALUE;
            w->shape_q[i][k] = (int32_t)q;
        }
    }
    w->shape_n = n;
    w->shape_iter = iterations;
    w->shape_shift = shift;
    w->shape_count = 0;
    for (first = 0; first < n;) {
        uint32_t c = shape_fit(w, first);
        if (c == 0 || w->shape_count == MBC_BS_MAX_SHAPE_PIECES)
            return MBC_ELIMIT;
        w->shape_pieces[w->shape_count].first = first;
        w->shape_pieces[w->shape_count].count = c;
        w->shape_count++;
        first += c;
    }
    w->shape_gen = (w->shape_gen + 1u) & 255u;
    w->shape_next = 0;
    w->car_next = 0;
    w->have_shape = 1;
    return MBC_OK;
}

/* ---- texture ------------------------------------------------------------ */

static int tex_body(mbc_bsw *w, pkt_state *st, uint32_t piece, const tex_piece *t)
{
    bs_tex_q h;
    bs_tex_piece g;
    unsigned s;
    h.gen = w->tex_gen;
    h.piece = piece;
    h.step_y = t->step_y;
    h.step_c = t->step_c;
    TRY(bs_seg_texture(&st->io.io, &st->coder, &w->lim, &h));
    bs_tex_piece_geom(w->cfg.tex_width, w->cfg.tex_height, piece, &g);
    for (s = 0; s < 16; s++) {
        int32_t q[3] = { t->q[s][0], t->q[s][1], t->q[s][2] };
        TRY(bs_tex_sample(&st->io.io, &st->coder, g.layer, q));
    }
    return MBC_OK;
}

int wr_encode_tex_piece(mbc_bsw *w, pkt_state *st, uint32_t piece)
{
    return tex_body(w, st, piece, &w->tex[piece]);
}

static int32_t quant(int32_t e, int32_t step)
{
    int64_t q = bs_round_div(e, step);
    return (int32_t)(q > 510 ? 510 : q < -510 ? -510 : q);
}

/* Code one block with the given steps, reconstructing into the mirror. */
static void tex_code_block(mbc_bsw *w, const bs_tex_piece *g, const int32_t target[16][3],
                           tex_piece *t)
{
    int32_t rec[16][3];
    unsigned s;
    for (s = 0; s < 16; s++) {
        int32_t pred[3], q[3], dg;
        bs_tex_predict(g, s, (const int32_t(*)[3])rec, w->mirror, w->cfg.tex_width, pred);
        q[0] = quant(target[s][1] - pred[1], t->step_y);
        dg = q[0] * t->step_y;
        q[1] = quant(target[s][0] - pred[0] - dg, t->step_c);
        q[2] = quant(target[s][2] - pred[2] - dg, t->step_c);
        bs_tex_reconstruct(pred, q, t->step_y, t->step_c, rec[s]);
        bs_tex_put(g, s, w->mirror, w->cfg.tex_width, rec[s]);
        t->q[s][0] = (int16_t)q[0];
        t->q[s][1] = (int16_t)q[1];
        t->q[s][2] = (int16_t)q[2];
    }
}

/* Mean colour of each sample's square of the source. */
static void tex_targets(const mbc_bsw *w, const uint8_t *rgb, const bs_tex_piece *g, int32_t target[16][3])
{
    uint32_t s, x, y, k, n = g->spacing * g->spacing, W = w->cfg.tex_width;
    for (s = 0; s < 16; s++) {
        uint32_t x0 = g->x + (s % 4u) * g->spacing, y0 = g->y + (s / 4u) * g->spacing;
        uint32_t sum[3] = { 0, 0, 0 };
        for (y = y0; y < y0 + g->spacing; y++)
            for (x = x0; x < x0 + g->spacing; x++)
                for (k = 0; k < 3; k++)
                    sum[k] += rgb[3u * (y * W + x) + k];
        for (k = 0; k < 3; k++)
            target[s][k] = (int32_t)((sum[k] + n / 2) / n);
    }
}

int mbc_bsw_set_texture(mbc_bsw *w, const uint8_t *rgb888, uint32_t step_y, uint32_t step_c,
                        uint16_t *mirror)
{
    static uint8_t buf[4 * MBC_BS_MAX_PACKET];
    uint16_t save[32 * 32];
    uint32_t W, H, p, x, y, t = BS_SEG_TEXTURE;
    if (!w || !rgb888 || step_y < 1 || step_y > 63 || step_c < 1 || step_c > 63)
        return MBC_EINVAL;
    if (!w->cfg.tex_width)
        return MBC_ESTATE;
    W = w->cfg.tex_width;
    H = w->cfg.tex_height;
    TRY(mbc_bsw_flush(w));
    free(w->tex);
    free(w->mirror);
    w->have_tex = 0;
    w->tex_total = bs_tex_piece_total(W, H);
    w->tex = calloc(w->tex_total, sizeof(*w->tex));
    w->mirror = calloc((size_t)W * H, sizeof(*w->mirror));
    if (!w->tex || !w->mirror)
        return MBC_ESMALL;
    w->tex_gen = (w->tex_gen + 1u) & 255u;
    /* piece order is parent before child, so the mirror holds exactly
     * what a receiver holds when it predicts each block */
    for (p = 0; p < w->tex_total; p++) {
        bs_tex_piece g;
        int32_t target[16][3];
        tex_piece *tp = &w->tex[p];
        uint32_t side;
        bs_tex_piece_geom(W, H, p, &g);
        side = 4u * g.spacing;
        tex_targets(w, rgb888, &g, target);
        for (y = 0; y < side; y++)
            for (x = 0; x < side; x++)
                save[y * side + x] = w->mirror[(g.y + y) * W + g.x + x];
        tp->step_y = (uint8_t)step_y;
        tp->step_c = (uint8_t)step_c;
        for (;;) {
            pkt_state st;
            tex_code_block(w, &g, (const int32_t(*)[3])target, tp);
            wr_scratch_open(w, &st, buf, sizeof(buf));
            bs_seg_type(&st.io.io, &st.coder, &t);
            if (tex_body(w, &st, p, tp) == MBC_OK && scratch_fits(w, &st))
                break;
            if (tp->step_y == 63 && tp->step_c == 63)
                return MBC_ELIMIT;
            /* too big for one packet: coarser steps for this block */
            for (y = 0; y < side; y++)
                for (x = 0; x < side; x++)
                    w->mirror[(g.y + y) * W + g.x + x] = save[y * side + x];
            tp->step_y = (uint8_t)(tp->step_y * 2u > 63u ? 63u : tp->step_y * 2u);
            tp->step_c = (uint8_t)(tp->step_c * 2u > 63u ? 63u : tp->step_c * 2u);
        }
    }
    if (mirror)
        memcpy(mirror, w->mirror, (size_t)W * H * sizeof(*mirror));
    w->tex_next = 0;
    w->tex_first_done = 0;
    w->car_next = 0;
    w->have_tex = 1;
    return MBC_OK;
}

/* ---- sending order ------------------------------------------------------ */

int wr_next_piece(const mbc_bsw *w, int repeat, uint32_t *index)
{
    uint32_t ns = w->have_shape ? w->shape_count : 0, nt = w->have_tex ? w->tex_total : 0, c;
    if (w->shape_next < ns) {
        *index = w->shape_next;
        return 1;
    }
    if (w->tex_next < nt) {
        *index = w->tex_next;
        return 2;
    }
    if (!repeat || ns + nt == 0)
        return 0;
    c = w->car_next % (ns + nt);
    *index = c < ns ? c : c - ns;
    return c < ns ? 1 : 2;
}

void wr_piece_sent(mbc_bsw *w, int kind, uint32_t index)
{
    uint32_t ns = w->have_shape ? w->shape_count : 0, nt = w->have_tex ? w->tex_total : 0;
    if (kind == 1)
        w->stats.shape_pieces++;
    else
        w->stats.tex_pieces++;
    if (kind == 1 && w->shape_next < ns && index == w->shape_next) {
        w->shape_next++;
    } else if (kind == 2 && w->tex_next < nt && index == w->tex_next) {
        if (++w->tex_next == nt)
            w->tex_first_done = 1;
    } else if (ns + nt) {
        w->car_next = (w->car_next + 1u) % (ns + nt);
    }
}

uint32_t mbc_bsw_pieces_pending(const mbc_bsw *w)
{
    uint32_t p = 0;
    if (w && w->have_shape)
        p += w->shape_count - w->shape_next;
    if (w && w->have_tex)
        p += w->tex_total - w->tex_next;
    return p;
}
