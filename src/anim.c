/* Animation engine state, queues and the per-frame updates of SPEC 6.2 and
 * 6.4 (eq 6.1-6.2). The mesh deformation is in anim_deform.c. */
#include <stddef.h>
#include <string.h>

#include "anim_internal.h"
#include "mbc/error.h"

/* Not inlined: -Os would copy its 64-bit division into each of five
 * callers (events, not frames: a call costs nothing that matters). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static uint32_t ms_to_frames(const mbc_anim *a, uint32_t ms)
{
    return (uint32_t)(((uint64_t)ms * a->fps + 500u) / 1000u);
}

size_t mbc_anim_size(uint32_t max_vertices, uint32_t max_triangles)
{
    (void)max_triangles;        /* normals accumulate per vertex: no per-triangle state */
    if (max_vertices < 3 || max_vertices > MBC_MODEL_MAX_VERTICES)
        return 0;
    return sizeof(mbc_anim) + (size_t)max_vertices * ANIM_BYTES_PER_VERTEX + MBC_MODEL_MAX_AUS * sizeof(anim_au);
}

size_t mbc_anim_size_for(const mbc_model *m)
{
    if (!m || m->vertex_count < 3 || m->au_count > MBC_MODEL_MAX_AUS)
        return 0;
    return sizeof(mbc_anim) + (size_t)m->vertex_count * ANIM_BYTES_PER_VERTEX + (size_t)m->au_count * sizeof(anim_au);
}

size_t mbc_anim_size_shared(const mbc_model *m, int positions_too)
{
    size_t n = mbc_anim_size_for(m);
    return n ? n - (size_t)m->vertex_count * (ANIM_NORMAL_BYTES + (positions_too ? ANIM_POSITION_BYTES : 0))
             : 0;
}

/* Cache each AU's rest vector D = V_effect - V_attach (eq 6.3-6.5) from
 * the current rest mesh. */
static void cache_aus(mbc_anim *a)
{
    const mbc_q16_t *rest = anim_rest(a);
    uint32_t i;
    int k;
    for (i = 0; i < a->au_count; i++) {
        anim_au *s = &anim_aus(a)[i];
        for (k = 0; k < 3; k++)
            s->rest_vec_q16[k] = rest[3u * s->effect + (uint32_t)k] - rest[3u * s->attach + (uint32_t)k];
    }
}

/* Most triangles around one vertex (the normal sums' bound), counted in
 * the normal accumulators before the first deformation. */
static uint32_t count_max_faces(mbc_anim *a)
{
    uint32_t *count = (uint32_t *)(void *)anim_nacc(a);
    uint32_t i, t, most = 0;
    for (i = 0; i < a->vertex_count; i++)
        count[i] = 0;
    for (t = 0; t < a->model.triangle_count; t++) {
        uint16_t v[3];
        mbc_model_triangle(&a->model, t, v);
        for (i = 0; i < 3; i++)
            if (++count[v[i]] > most)
                most = count[v[i]];
    }
    return most;
}

static int init_engine(mbc_anim *a, size_t size, const mbc_model *m, uint32_t fps, int32_t *nacc_ext,
                       mbc_q16_t *pos_ext)
{
    uint32_t i;
    mbc_jaw_info jaw;
    if (!a || !m || !m->base || fps < MBC_ANIM_MIN_FPS || fps > MBC_ANIM_MAX_FPS)
        return MBC_EINVAL;
    if (m->au_count > MBC_MODEL_MAX_AUS)
        return MBC_ELIMIT;
    if (size < (nacc_ext ? mbc_anim_size_shared(m, pos_ext != NULL) : mbc_anim_size_for(m)))
        return MBC_ESMALL;
    a->nacc_ext = nacc_ext;
    a->pos_ext = pos_ext;
    a->model = *m;
    a->fps = fps;
    a->frame = 0;
    a->vertex_count = m->vertex_count;
    a->rest_return_frames = ms_to_frames(a, MBC_ANIM_DEFAULT_REST_MS);
    a->au_count = m->au_count;
    a->jaw_au = -1;
    for (i = 0; i < m->au_count; i++) {
        mbc_au_info info;
        anim_au *s = &anim_aus(a)[i];
        mbc_model_au(m, i, &info);
        s->attach = info.attach;
        s->effect = info.effect;
        s->min_q16 = (mbc_q16_t)info.min_pct * MBC_Q16_ONE;
        s->max_q16 = (mbc_q16_t)info.max_pct * MBC_Q16_ONE;
        s->stat_q16 = (mbc_q16_t)info.stationary_pct * MBC_Q16_ONE;
        s->cur_q16 = s->dst_q16 = s->stat_q16;
        s->finish = 0;
        s->influence_first = info.influence_first;
        s->influence_count = info.influence_count;
    }
    if (mbc_model_jaw(m, &jaw) == MBC_OK) {
        a->jaw_au = jaw.au;
        a->jaw = jaw;
    }
    for (i = 0; i < m->vertex_count; i++)
        mbc_model_vertex(m, i, anim_rest(a) + 3 * i);
    a->max_faces = count_max_faces(a);
    mbc_anim_clear_queues(a);
    a->face_busy_until = 0;
    a->resting = 1;
    mbc_pose_identity(&a->pose);
    for (i = 0; i < ANIM_CHANNELS; i++)
        a->chan[i].active = 0;
    cache_aus(a);
    mbc_anim_deform(a);
    return MBC_OK;
}

int mbc_anim_init(mbc_anim *a, size_t size, const mbc_model *m, uint32_t fps)
{
    return init_engine(a, size, m, fps, NULL, NULL);
}

int mbc_anim_init_shared(mbc_anim *a, size_t size, const mbc_model *m, uint32_t fps,
                         void *normal_mem, size_t normal_bytes, void *position_mem,
                         size_t position_bytes)
{
    if (!normal_mem || ((uintptr_t)normal_mem & 3u) != 0 || !m ||
        normal_bytes < (size_t)m->vertex_count * ANIM_NORMAL_BYTES)
        return MBC_EINVAL;
    if (position_mem) {
        /* 8-byte aligned (it is also mbc_anim_scratch), apart from normal_mem */
        const uintptr_t p = (uintptr_t)position_mem, n = (uintptr_t)normal_mem;
        if ((p & 7u) != 0 || position_bytes < (size_t)m->vertex_count * ANIM_POSITION_BYTES ||
            (p < n + normal_bytes && n < p + position_bytes))
            return MBC_EINVAL;
    }
    return init_engine(a, size, m, fps, (int32_t *)normal_mem, (mbc_q16_t *)position_mem);
}

int mbc_anim_set_rest(mbc_anim *a, const mbc_q16_t *xyz_q16, uint32_t vertex_count)
{
    uint32_t i;
    if (!a || !xyz_q16 || vertex_count != a->vertex_count)
        return MBC_EINVAL;
    for (i = 0; i < 3 * vertex_count; i++)
        if (xyz_q16[i] <= -MBC_MODEL_MAX_COORD_Q16 || xyz_q16[i] >= MBC_MODEL_MAX_COORD_Q16)
            return MBC_EVALUE;
    for (i = 0; i < 3 * vertex_count; i++)
        anim_rest(a)[i] = xyz_q16[i];
    cache_aus(a);
    mbc_anim_deform(a);
    return MBC_OK;
}

void mbc_anim_clear_queues(mbc_anim *a)
{
    a->face_head = a->face_len = 0;
    a->motion_head = a->motion_len = 0;
}

void mbc_anim_set_rest_return(mbc_anim *a, uint32_t ms)
{
    a->rest_return_frames = ms_to_frames(a, ms);
}

static uint32_t start_frame(const mbc_anim *a, uint32_t start_ms)
{
    return ms_to_frames(a, start_ms);
}

/* Queues keep their entries in start order. A new entry goes after every
 * entry that starts no later (stable); when the queue is full, the entry
 * that starts last is dropped if the new one starts earlier, otherwise the
 * new one is refused. So a corrupt event far in the future can never block
 * the events that come after it. Work: at most MBC_ANIM_QUEUE_LEN moves. */
/* Both queues hold events whose first member is start_ms (uint32_t): one
 * routine for both, over `size`-byte entries. */
typedef char anim_start_first_[offsetof(mbc_face_event, start_ms) == 0 &&
                               offsetof(mbc_motion_event, start_ms) == 0 ? 1 : -1];
static uint32_t entry_start(const uint8_t *q, size_t size, uint32_t slot)
{
    return *(const uint32_t *)(const void *)(q + size * slot);
}

static int queue_slot(uint8_t *q, size_t size, uint32_t head, uint8_t *len_io, uint32_t start_ms,
                      uint32_t *slot)
{
    uint32_t len = *len_io, pos = len, k;
    while (pos > 0 && entry_start(q, size, (head + pos - 1) % MBC_ANIM_QUEUE_LEN) > start_ms)
        pos--;
    if (len >= MBC_ANIM_QUEUE_LEN) {
        if (pos >= len)
            return MBC_ESMALL;
        len--;                              /* drop the latest entry */
    }
    for (k = len; k > pos; k--)
        memcpy(q + size * ((head + k) % MBC_ANIM_QUEUE_LEN),
               q + size * ((head + k - 1) % MBC_ANIM_QUEUE_LEN), size);
    *slot = (head + pos) % MBC_ANIM_QUEUE_LEN;
    *len_io = (uint8_t)(len + 1);
    return MBC_OK;
}

int mbc_anim_push_face(mbc_anim *a, const mbc_face_event *e)
{
    uint32_t slot;
    if (!a || !e)
        return MBC_EINVAL;
    if ((e->kind == MBC_FACE_AU && e->index >= a->au_count) ||
        (e->kind == MBC_FACE_FEP && e->index >= a->model.fep_count) || e->kind > MBC_FACE_FEP)
        return MBC_EINDEX;
    if (queue_slot((uint8_t *)(void *)a->face_q, sizeof a->face_q[0], a->face_head, &a->face_len, e->start_ms,
                   &slot) != MBC_OK)
        return MBC_ESMALL;
    a->face_q[slot] = *e;
    return MBC_OK;
}

int mbc_anim_push_motion(mbc_anim *a, const mbc_motion_event *e)
{
    uint32_t slot;
    if (!a || !e)
        return MBC_EINVAL;
    if ((e->mask & ~(uint32_t)(2 * MBC_MOTION_SCALE - 1)) ||
        ((e->mask & MBC_MOTION_SCALE) && (e->from.scale_q16 <= 0 || e->to.scale_q16 <= 0)))
        return MBC_EVALUE;
    if (queue_slot((uint8_t *)(void *)a->motion_q, sizeof a->motion_q[0], a->motion_head, &a->motion_len,
                   e->start_ms, &slot) != MBC_OK)
        return MBC_ESMALL;
    a->motion_q[slot] = *e;
    return MBC_OK;
}

static mbc_q16_t clamp_au(const anim_au *s, mbc_q16_t v)
{
    return mbc_clamp32(v, s->min_q16, s->max_q16);
}

static void set_destination(anim_au *s, mbc_q16_t dst, uint32_t finish)
{
    s->dst_q16 = clamp_au(s, dst);
    s->finish = finish;
}

/* FEP: listed AUs to E_stat + (pct - E_stat) * intensity / 100, all others
 * to E_stat (SPEC 6.2: an expression is one parameter). */
static void start_fep(mbc_anim *a, uint32_t fep, mbc_q16_t intensity_q16, uint32_t finish)
{
    mbc_fep_info f;
    uint32_t i, k;
    intensity_q16 = mbc_clamp32(intensity_q16, 0, 100 * MBC_Q16_ONE);
    for (i = 0; i < a->au_count; i++)
        set_destination(&anim_aus(a)[i], anim_aus(a)[i].stat_q16, finish);
    mbc_model_fep(&a->model, fep, &f);
    for (k = f.first; k < (uint32_t)f.first + f.count; k++) {
        uint16_t au;
        int16_t pct;
        anim_au *s;
        int64_t delta;
        mbc_model_fep_entry(&a->model, k, &au, &pct);
        s = &anim_aus(a)[au];
        delta = ((int64_t)pct * MBC_Q16_ONE - s->stat_q16) * intensity_q16;
        set_destination(s, s->stat_q16 + (mbc_q16_t)(delta / (100 * MBC_Q16_ONE)), finish);
    }
}

/* Start the facial events due before `now` (the frame being computed). */
static void start_face_events(mbc_anim *a, uint32_t now)
{
    while (a->face_len) {
        const mbc_face_event *e = &a->face_q[a->face_head];
        uint32_t s = start_frame(a, e->start_ms), finish, busy;
        if (s >= now)
            break;
        if (s < now - 1)
            s = now - 1;                   /* late: starts at the next frame */
        finish = s + ms_to_frames(a, e->duration_ms);
        if (finish < now)
            finish = now;
        if (e->kind == MBC_FACE_AU)
            set_destination(&anim_aus(a)[e->index], e->value_q16, finish);
        else
            start_fep(a, e->index, e->value_q16, finish);
        busy = finish + ms_to_frames(a, e->hold_ms);
        a->face_busy_until = busy > a->face_busy_until ? busy : a->face_busy_until;
        a->resting = 0;
        a->face_head = (uint8_t)((a->face_head + 1) % MBC_ANIM_QUEUE_LEN);
        a->face_len--;
    }
    /* SPEC 6.4: when the facial queue runs out, every AU returns to rest. */
    if (!a->face_len && !a->resting && now - 1 >= a->face_busy_until) {
        uint32_t i;
        for (i = 0; i < a->au_count; i++)
            set_destination(&anim_aus(a)[i], anim_aus(a)[i].stat_q16, now - 1 + a->rest_return_frames);
        a->resting = 1;
    }
}

/* eq 6.1-6.2: E <- E + (E_dst - E) sigma, sigma = 1 / frames left. */
static void update_extensions(mbc_anim *a, uint32_t now)
{
    uint32_t i;
    for (i = 0; i < a->au_count; i++) {
        anim_au *s = &anim_aus(a)[i];
        if (s->cur_q16 == s->dst_q16)
            continue;
        if (s->finish <= now)
            s->cur_q16 = s->dst_q16;
        else
            s->cur_q16 += (mbc_q16_t)(((int64_t)s->dst_q16 - s->cur_q16) / (int64_t)(s->finish - (now - 1)));
    }
}

static mbc_q16_t pose_component(const mbc_pose *p, uint32_t c)
{
    return c < 3 ? p->rot[c] : c < 6 ? p->translate_q16[c - 3] : p->scale_q16;
}

static void set_pose_component(mbc_pose *p, uint32_t c, mbc_q16_t v)
{
    if (c < 3)
        p->rot[c] = v;
    else if (c < 6)
        p->translate_q16[c - 3] = v;
    else
        p->scale_q16 = v;
}

static const uint32_t channel_mask[ANIM_CHANNELS] = {
    MBC_MOTION_ROT_X, MBC_MOTION_ROT_Y, MBC_MOTION_ROT_Z,
    MBC_MOTION_TRANSLATE, MBC_MOTION_TRANSLATE, MBC_MOTION_TRANSLATE, MBC_MOTION_SCALE
};

static void start_motion_events(mbc_anim *a, uint32_t now)
{
    while (a->motion_len) {
        const mbc_motion_event *e = &a->motion_q[a->motion_head];
        uint32_t s = start_frame(a, e->start_ms), c;
        /* a motion shows its `from` at its start frame (a late one: now) */
        if (s > now)
            break;
        if (s < now)
            s = now;
        for (c = 0; c < ANIM_CHANNELS; c++) {
            anim_channel *ch = &a->chan[c];
            if (!(e->mask & channel_mask[c]))
                continue;
            ch->from = pose_component(&e->from, c);
            ch->to = pose_component(&e->to, c);
            ch->start = s;
            ch->finish = s + ms_to_frames(a, e->duration_ms);
            ch->active = 1;
        }
        a->motion_head = (uint8_t)((a->motion_head + 1) % MBC_ANIM_QUEUE_LEN);
        a->motion_len--;
    }
}

/* Global motion: each channel linear from `from` to `to`, exact at the end. */
static void update_pose(mbc_anim *a, uint32_t now)
{
    uint32_t c;
    for (c = 0; c < ANIM_CHANNELS; c++) {
        anim_channel *ch = &a->chan[c];
        mbc_q16_t v;
        if (!ch->active)
            continue;
        if (now >= ch->finish) {
            v = ch->to;
            ch->active = 0;
        } else {
            int64_t span = (int64_t)ch->to - ch->from;
            v = (mbc_q16_t)(ch->from + span * (int64_t)(now - ch->start) / (int64_t)(ch->finish - ch->start));
        }
        set_pose_component(&a->pose, c, v);
    }
}

void mbc_anim_get_state(const mbc_anim *a, mbc_anim_state *s)
{
    uint32_t i;
    for (i = 0; i < a->au_count; i++) {
        const anim_au *u = &anim_aus(a)[i];
        s->au_q16[i] = u->cur_q16;
        s->au_dst_q16[i] = u->dst_q16;
        s->au_finish[i] = u->cur_q16 != u->dst_q16 ? u->finish : a->frame;
    }
    s->pose = s->pose_from = s->pose_to = a->pose;
    for (i = 0; i < ANIM_CHANNELS; i++) {
        const anim_channel *ch = &a->chan[i];
        s->pose_start[i] = s->pose_finish[i] = a->frame;
        if (ch->active && ch->finish > a->frame) {
            set_pose_component(&s->pose_from, i, ch->from);
            set_pose_component(&s->pose_to, i, ch->to);
            s->pose_start[i] = ch->start;
            s->pose_finish[i] = ch->finish;
        }
    }
    /* a busy time in the past means the same at any past frame */
    s->face_busy_until = a->face_busy_until > a->frame ? a->face_busy_until : a->frame;
    s->resting = (uint8_t)a->resting;
}

int mbc_anim_set_state(mbc_anim *a, const mbc_anim_state *s, uint32_t au_first, uint32_t au_n, int with_pose)
{
    uint32_t i;
    if (!a || !s || au_first > a->au_count || au_n > a->au_count - au_first ||
        (with_pose && (s->pose.scale_q16 <= 0 || s->pose_to.scale_q16 <= 0)))
        return MBC_EINVAL;
    for (i = au_first; i < au_first + au_n; i++) {
        anim_au *u = &anim_aus(a)[i];
        u->cur_q16 = clamp_au(u, s->au_q16[i]);
        u->dst_q16 = s->au_finish[i] > a->frame ? clamp_au(u, s->au_dst_q16[i]) : u->cur_q16;
        u->finish = s->au_finish[i] > a->frame ? s->au_finish[i] : a->frame;
    }
    if (!with_pose)
        return MBC_OK;
    a->pose = s->pose;
    for (i = 0; i < ANIM_CHANNELS; i++) {
        anim_channel *ch = &a->chan[i];
        ch->active = s->pose_finish[i] > a->frame && s->pose_start[i] < s->pose_finish[i];
        ch->from = pose_component(&s->pose_from, i);
        ch->to = pose_component(&s->pose_to, i);
        ch->start = s->pose_start[i];
        ch->finish = s->pose_finish[i];
    }
    a->face_busy_until = s->face_busy_until;
    a->resting = s->resting ? 1u : 0u;
    return MBC_OK;
}

void mbc_anim_step(mbc_anim *a)
{
    uint32_t now = ++a->frame;
    start_face_events(a, now);
    update_extensions(a, now);
    start_motion_events(a, now);
    update_pose(a, now);
}

uint32_t mbc_anim_frame(const mbc_anim *a) { return a->frame; }

void mbc_anim_set_frame(mbc_anim *a, uint32_t frame)
{
    a->frame = frame;
    if (a->face_busy_until < frame)
        a->face_busy_until = frame;
}

mbc_q16_t mbc_anim_au_extension(const mbc_anim *a, uint32_t au)
{
    return au < a->au_count ? anim_aus(a)[au].cur_q16 : 0;
}

void mbc_anim_pose(const mbc_anim *a, mbc_pose *pose) { *pose = a->pose; }

int mbc_anim_at_rest(const mbc_anim *a)
{
    uint32_t i;
    if (a->face_len || a->motion_len)
        return 0;
    for (i = 0; i < a->au_count; i++) {
        const anim_au *u = &anim_aus(a)[i];
        if (u->cur_q16 != u->stat_q16 || u->dst_q16 != u->stat_q16)
            return 0;
    }
    return 1;
}
