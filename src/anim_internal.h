/* Private layout of the animation engine state (include/mbc/anim.h). One
 * flat block: this header, then the per-vertex arrays. No pointers inside,
 * so a memcpy of the block is an independent engine. */
#ifndef MBC_ANIM_INTERNAL_H
#define MBC_ANIM_INTERNAL_H

#include "mbc/anim.h"

/* Per vertex: rest xyz, then (unless they live in caller memory,
 * mbc_anim_init_shared) deformed xyz (int32) and the normal accumulators
 * xyz (int32 sums of rounded face cross products; the normals, int16 xyz,
 * are written over their start). */
#define ANIM_REST_BYTES (3 * 4)
#define ANIM_POSITION_BYTES (3 * 4)
#define ANIM_NORMAL_BYTES (3 * 4)
#define ANIM_BYTES_PER_VERTEX (ANIM_REST_BYTES + ANIM_POSITION_BYTES + ANIM_NORMAL_BYTES)
#define ANIM_CHANNELS MBC_POSE_CHANNELS

typedef struct anim_au {
    mbc_q16_t cur_q16, dst_q16;   /* extension, percent Q16.16 */
    uint32_t finish;              /* frame at which cur reaches dst (eq 6.2) */
    mbc_q16_t min_q16, max_q16, stat_q16;
    mbc_q16_t rest_vec_q16[3];    /* D = V_effect - V_attach at rest (eq 6.3) */
    uint32_t influence_first, influence_count;
    uint16_t attach, effect;
} anim_au;

typedef struct anim_channel {
    mbc_q16_t from, to;
    uint32_t start, finish;
    uint32_t active;
} anim_channel;

struct mbc_anim {
    mbc_model model;
    mbc_jaw_info jaw;
    int32_t jaw_au;               /* -1: no jaw */
    uint32_t fps, frame, vertex_count, au_count;
    uint32_t max_faces;           /* most triangles around one vertex (normal sums) */
    int32_t *nacc_ext;            /* the normal accumulators in caller memory, or NULL */
    mbc_q16_t *pos_ext;           /* the deformed positions in caller memory, or NULL
                                     (both NULL: a memcpy of the block is an independent engine) */
    uint32_t rest_return_frames, face_busy_until, resting;
    mbc_face_event face_q[MBC_ANIM_QUEUE_LEN];
    mbc_motion_event motion_q[MBC_ANIM_QUEUE_LEN];
    uint8_t face_head, face_len, motion_head, motion_len;
    anim_channel chan[ANIM_CHANNELS];
    mbc_pose pose;
    int64_t vertex_data[1];       /* start of the per-vertex arrays (8-byte aligned),
                                     then au_count anim_au */
};

/* Layout after the header: rest, the deformed positions and the normal
 * accumulators when they are the engine's own, then the AU states (so a
 * model with few AUs needs no room for MBC_MODEL_MAX_AUS of them). */
static inline mbc_q16_t *anim_rest(mbc_anim *a) { return (mbc_q16_t *)(void *)a->vertex_data; }
static inline mbc_q16_t *anim_pos(mbc_anim *a)
{
    return a->pos_ext ? a->pos_ext : anim_rest(a) + 3 * a->vertex_count;
}
static inline int32_t *anim_nacc(mbc_anim *a)
{
    return a->nacc_ext ? a->nacc_ext : anim_rest(a) + 3 * a->vertex_count * (a->pos_ext ? 1u : 2u);
}
static inline anim_au *anim_aus(const mbc_anim *a)
{
    size_t per_vertex = ANIM_REST_BYTES + (a->pos_ext ? 0 : ANIM_POSITION_BYTES) +
                        (a->nacc_ext ? 0 : ANIM_NORMAL_BYTES);
    return (anim_au *)(void *)((uint8_t *)(void *)((mbc_anim *)a)->vertex_data +
                               (size_t)a->vertex_count * per_vertex);
}
static inline int16_t *anim_norm(mbc_anim *a) { return (int16_t *)(void *)anim_nacc(a); }

/* The vertex normals of the deformed positions, in place of their sums
 * (anim_normals.c). */
void anim_compute_normals(mbc_anim *a);

#endif
