/* Quantisation rules and range checks: see bs_quant.h. */
#include "bs_quant.h"
#include "mbc/error.h"

int32_t bs_channel_step(const mbc_bs_session *s, unsigned c)
{
    unsigned g = bs_channel_group(c);
    return (int32_t)1 << (g == 0 ? s->rot_shift : g == 1 ? s->trans_shift : s->scale_shift);
}

uint32_t bs_ticks_to_ms(uint32_t tick, uint32_t fps)
{
    return (uint32_t)(((uint64_t)tick * 1000u + fps / 2) / fps);
}

uint32_t bs_ms_to_ticks(uint32_t ms, uint32_t fps)
{
    return (uint32_t)(((uint64_t)ms * fps + 500u) / 1000u);   /* as mbc_anim's frames */
}

uint32_t bs_tex_piece_total(uint32_t w, uint32_t h)
{
    return (w / 32u) * (h / 32u) * 85u;
}

/* bs_round_div in 32 bits, for the limits: |v| <= 1000 % in Q16.16 (the
 * loader keeps an AU's stationary value within its +-1000 % range), < 2^26,
 * and 0 < step <= 255 * 4096 < 2^20, so v +- step / 2 fits. */
static int32_t round_div32(int32_t v, int32_t step)
{
    return v >= 0 ? (v + step / 2) / step : -((-v + step / 2) / step);
}

void bs_limits_init(bs_limits *lim, const mbc_model *m, const mbc_bs_session *s)
{
    int32_t step = bs_au_step_q16(s);
    uint32_t i;
    lim->au_count = m->au_count;
    lim->fep_count = m->fep_count;
    lim->vertex_count = m->vertex_count;
    lim->tex_pieces = bs_tex_piece_total(s->tex_width, s->tex_height);
    for (i = 0; i < MBC_MODEL_MAX_AUS; i++)
        lim->au_stat_q[i] = 0;
    for (i = 0; i < m->au_count && i < MBC_MODEL_MAX_AUS; i++) {
        mbc_au_info au;
        mbc_model_au(m, i, &au);
        lim->au_stat_q[i] = round_div32((int32_t)au.stationary_pct * 65536, step);
    }
    lim->fep_full_q = round_div32(100 * 65536, step);
    for (i = 0; i < BS_CHANNELS; i++)
        lim->neutral_q[i] = i == 6 ? (int32_t)(65536 >> s->scale_shift) : 0;
}

int bs_deq_au(const mbc_bs_session *s, int32_t q, mbc_q16_t *v)
{
    int64_t x = (int64_t)q * bs_au_step_q16(s);
    if (x > BS_MAX_PCT_Q16 || x < -BS_MAX_PCT_Q16)
        return MBC_EVALUE;
    *v = (mbc_q16_t)x;
    return MBC_OK;
}

int bs_deq_fep(const mbc_bs_session *s, int32_t q, mbc_q16_t *v)
{
    int rc = bs_deq_au(s, q, v);
    if (rc == MBC_OK)
        *v = mbc_clamp32(*v, 0, 100 * 65536);
    return rc;
}

int bs_deq_channel(const mbc_bs_session *s, unsigned c, int32_t q, int32_t *v)
{
    int64_t x = (int64_t)q * bs_channel_step(s, c);
    unsigned g = bs_channel_group(c);
    int64_t lim = g == 0 ? BS_MAX_ROT : g == 1 ? BS_MAX_TRANS : BS_MAX_SCALE;
    if (x > lim || x < -lim || (g == 2 && x <= 0))
        return MBC_EVALUE;
    *v = (int32_t)x;
    return MBC_OK;
}

void bs_pose_set(mbc_pose *p, unsigned c, int32_t v)
{
    if (c < 3)
        p->rot[c] = v;
    else if (c < 6)
        p->translate_q16[c - 3] = v;
    else
        p->scale_q16 = v;
}

int32_t bs_pose_get(const mbc_pose *p, unsigned c)
{
    return c < 3 ? p->rot[c] : c < 6 ? p->translate_q16[c - 3] : p->scale_q16;
}

int bs_deq_refresh(const mbc_bs_session *s, const bs_refresh_q *q, mbc_anim_state *st)
{
    uint32_t i, frame = q->tick ? q->tick - 1u : 0u;
    int rc;
    for (i = q->au_first; i < q->au_first + q->au_n; i++) {
        if ((rc = bs_deq_au(s, q->au[i], &st->au_q16[i])) != MBC_OK ||
            (rc = bs_deq_au(s, q->au_dst[i], &st->au_dst_q16[i])) != MBC_OK)
            return rc;
        st->au_finish[i] = frame + q->au_left[i];
    }
    if (q->au_first != 0)
        return MBC_OK;
    mbc_pose_identity(&st->pose);
    mbc_pose_identity(&st->pose_to);
    /* a moving channel goes on from its value now */
    for (i = 0; i < BS_CHANNELS; i++) {
        int32_t v, to;
        if ((rc = bs_deq_channel(s, i, q->pose[i], &v)) != MBC_OK ||
            (rc = bs_deq_channel(s, i, q->pose_to[i], &to)) != MBC_OK)
            return rc;
        bs_pose_set(&st->pose, i, v);
        bs_pose_set(&st->pose_to, i, to);
        st->pose_start[i] = frame;
        st->pose_finish[i] = frame + q->pose_left[i];
    }
    st->pose_from = st->pose;
    st->face_busy_until = frame + q->busy_left;
    st->resting = (uint8_t)q->resting;
    return MBC_OK;
}
