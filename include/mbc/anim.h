/* Animation engine (SPEC 6.2, 6.4): per-AU extension state updated each
 * frame by eq 6.1-6.2, effect-vertex displacement by eq 6.3-6.5 spread with
 * the packer's eq 4.1 influence lists, jaw rotation driven by AU26, FEPs,
 * the facial action queue and the global motion queue, and vertex normals.
 *
 * Memory: the state is one flat block in caller memory, sized by
 * mbc_anim_size() and set up by mbc_anim_init(); no heap, no float; a
 * shallow copy (memcpy of the block) is an independent engine.
 *
 * Time: everything advances in whole frames at a fixed rate f (5..60 fps).
 * Event times and durations are milliseconds, converted to frames as
 * round(ms * f / 1000). An extension moves by eq 6.1-6.2
 *   E <- E + (E_dst - E) / n,   n = frames left until the finish frame
 * so it equals E_dst exactly at the finish frame, at any frame rate.
 *
 * Rest: the model's (or person's) rest mesh is the pose where every AU is
 * at its stationary extension. An AU at extension E moves its effect
 * vertex by D (E - E_stat) / 100, D = V_effect - V_attach at rest (eq 6.3-6.5
 * with the rest mesh as the stationary pose; for E_stat = 100 this is
 * exactly V_effect = D E / 100 + V_attach). Displacements of all AUs are
 * summed over the rest mesh, so the result does not depend on AU order and
 * an AU back at E_stat contributes exactly nothing: returning to rest
 * restores the rest mesh bit for bit, however long the run.
 *
 * Formats: extensions are percent in Q16.16 (100 % = 100 << 16), intensities
 * percent Q16.16 (0..100 %), positions Q16.16 model units, normals Q2.14. */
#ifndef MBC_ANIM_H
#define MBC_ANIM_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/fixed.h"
#include "mbc/model.h"
#include "mbc/transform.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MBC_ANIM_QUEUE_LEN 32      /* entries per queue */
#define MBC_ANIM_MIN_FPS 5
#define MBC_ANIM_MAX_FPS 60
#define MBC_ANIM_DEFAULT_REST_MS 500 /* return-to-rest time when the facial queue runs out */

typedef struct mbc_anim mbc_anim;   /* opaque */

/* Facial action queue entry (SPEC 6.4): an AU to a destination, or a FEP at
 * an intensity. A FEP sets the destination of EVERY AU: its listed AUs to
 * E_stat + (pct - E_stat) * intensity / 100, all others to E_stat. */
enum mbc_face_kind { MBC_FACE_AU = 0, MBC_FACE_FEP = 1 };
typedef struct mbc_face_event {
    uint32_t start_ms;        /* when it starts, from mbc_anim_init (time 0) */
    uint32_t duration_ms;     /* transition time to the destination (0 = next frame) */
    uint32_t hold_ms;         /* how long the queue stays busy after arriving */
    uint8_t kind;             /* enum mbc_face_kind */
    uint8_t reserved;
    uint16_t index;           /* AU index or FEP index in the model */
    mbc_q16_t value_q16;      /* AU: extension percent (clamped to the AU's range);
                                 FEP: intensity percent 0..100 (clamped) */
} mbc_face_event;

/* Global motion queue entry (SPEC 6.1, 6.4): the components in `mask` go
 * linearly from `from` to `to` over the duration; the others hold. A
 * rotation from -20 to +20 degrees about Y is mask MBC_MOTION_ROT_Y. */
enum {
    MBC_MOTION_ROT_X = 1, MBC_MOTION_ROT_Y = 2, MBC_MOTION_ROT_Z = 4,
    MBC_MOTION_TRANSLATE = 8, MBC_MOTION_SCALE = 16
};
typedef struct mbc_motion_event {
    uint32_t start_ms, duration_ms;
    uint32_t mask;
    mbc_pose from, to;
} mbc_motion_event;

/* Bytes of state for a model of up to max_vertices vertices and
 * max_triangles triangles (0 when too large). */
size_t mbc_anim_size(uint32_t max_vertices, uint32_t max_triangles);
/* Bytes of state for model m exactly (its AU count; 0 when too large):
 * what mbc_anim_init needs at least. */
size_t mbc_anim_size_for(const mbc_model *m);
/* Set up the engine in caller memory `a` (size bytes from mbc_anim_size,
 * 8-byte aligned) for model m at fps frames per second; the rest mesh
 * is the model's. The model must stay loaded while the engine is used.
 * Errors: MBC_EINVAL (NULL, fps outside 5..60), MBC_ESMALL, MBC_ELIMIT. */
int mbc_anim_init(mbc_anim *a, size_t size, const mbc_model *m, uint32_t fps);
/* The same engine with its normal sums and normals (12 bytes a vertex) in
 * caller memory normal_mem (4-byte aligned, normal_bytes >= 12 *
 * vertex_count) instead of the state, and, unless position_mem is NULL,
 * its deformed positions too (position_bytes >= 12 * vertex_count, 8-byte
 * aligned, apart from normal_mem): mbc_anim_size_shared(m, position_mem !=
 * NULL) bytes of state. Every deformation (mbc_anim_deform,
 * mbc_anim_set_rest, the init itself) rewrites both; between deformations
 * the caller may use them for anything once it has read the normals and
 * the positions (the decoder lends the renderer's vertex cache,
 * mbc_render_vertex_memory, and band memory, mbc_render_band_memory). A
 * memcpy of such a state shares them. MBC_EINVAL also for bad memory. */
size_t mbc_anim_size_shared(const mbc_model *m, int positions_too);
int mbc_anim_init_shared(mbc_anim *a, size_t size, const mbc_model *m, uint32_t fps,
                         void *normal_mem, size_t normal_bytes, void *position_mem,
                         size_t position_bytes);
/* Replace the rest mesh (the person's model, SPEC 4): xyz_q16 holds
 * 3 * vertex_count values. The AU state and the pose are kept (a model
 * update arriving mid-expression does not reset the face). */
int mbc_anim_set_rest(mbc_anim *a, const mbc_q16_t *xyz_q16, uint32_t vertex_count);

/* Queue an event. Each queue keeps its entries in start order (an event
 * that starts earlier than queued ones is inserted before them, after
 * those with the same start). A full queue (MBC_ANIM_QUEUE_LEN entries)
 * drops its latest entry for an earlier new one, and refuses a new one
 * that would be the latest (MBC_ESMALL). An event whose start lies in the
 * past starts at the next frame. MBC_EINDEX: AU / FEP not in the model;
 * MBC_EVALUE: bad motion mask or scale. */
int mbc_anim_push_face(mbc_anim *a, const mbc_face_event *e);
int mbc_anim_push_motion(mbc_anim *a, const mbc_motion_event *e);
/* Drop every pending event of both queues (the state stays where it is). */
void mbc_anim_clear_queues(mbc_anim *a);
/* Set how long the return to rest takes when the facial queue runs out. */
void mbc_anim_set_rest_return(mbc_anim *a, uint32_t ms);

/* The whole state of the engine between frames, apart from the queues: what
 * a refresh point of the bitstream carries (docs/bitstream.md, REFRESH), so
 * that a receiver which takes it continues every running transition as a
 * receiver fed from the start does. Frames are absolute (mbc_anim_frame). */
#define MBC_POSE_CHANNELS 7        /* rot x, y, z, translate x, y, z, scale */
typedef struct mbc_anim_state {
    mbc_q16_t au_q16[MBC_MODEL_MAX_AUS];     /* current extension of each AU */
    mbc_q16_t au_dst_q16[MBC_MODEL_MAX_AUS]; /* its destination (eq 6.1-6.2) */
    uint32_t au_finish[MBC_MODEL_MAX_AUS];   /* frame it reaches it (<= now: still) */
    mbc_pose pose;                           /* current pose */
    mbc_pose pose_from, pose_to;             /* each moving channel goes linearly from ... to */
    uint32_t pose_start[MBC_POSE_CHANNELS];  /* ... from this frame ... */
    uint32_t pose_finish[MBC_POSE_CHANNELS]; /* ... to this one (<= now: still) */
    uint32_t face_busy_until;                /* facial queue busy up to this frame (SPEC 6.4) */
    uint8_t resting;                         /* 1: the return to rest has been started */
} mbc_anim_state;

/* Read the state (every AU of the model, the pose and its motions). */
void mbc_anim_get_state(const mbc_anim *a, mbc_anim_state *s);
/* Set the state outright (a refresh point, which may come in parts): each
 * AU i in [au_first, au_first + au_n) takes au_q16[i] and moves to
 * au_dst_q16[i] by eq 6.1-6.2 until au_finish[i] (values clamped to the
 * AU's range). With with_pose, also the pose: a channel whose pose_finish
 * lies after the current frame moves on linearly from pose_from at
 * pose_start to pose_to at pose_finish, the others stop; and the facial
 * queue's busy time and rest flag. Pending queue entries stay. MBC_EINVAL on NULL, AUs outside the
 * model's, or a scale <= 0. */
int mbc_anim_set_state(mbc_anim *a, const mbc_anim_state *s, uint32_t au_first, uint32_t au_n, int with_pose);

/* Advance one frame: start due events, apply eq 6.1-6.2 to every AU and the
 * motion interpolation to the pose. Work: O(AUs + events started). */
void mbc_anim_step(mbc_anim *a);
/* Set the frame clock (a receiver joining a session late takes the
 * session's time from the packet); the state is unchanged. */
void mbc_anim_set_frame(mbc_anim *a, uint32_t frame);
/* Current frame number (0 after init; +1 per mbc_anim_step). */
uint32_t mbc_anim_frame(const mbc_anim *a);
/* Current extension (percent Q16.16) of AU i, and the current pose. */
mbc_q16_t mbc_anim_au_extension(const mbc_anim *a, uint32_t au);
void mbc_anim_pose(const mbc_anim *a, mbc_pose *pose);
/* 1 when both queues are empty and every AU rests at its stationary value. */
int mbc_anim_at_rest(const mbc_anim *a);

/* Deform the rest mesh by the current AU state: AU displacements, then the
 * jaw rotation, then vertex normals. Work: O(influence entries + jaw
 * vertices + triangles + vertices). */
void mbc_anim_deform(mbc_anim *a);
/* Results of the last mbc_anim_deform (arrays of 3 * vertex_count, in the
 * state or in the caller memory of mbc_anim_init_shared; valid until the
 * next deform, or until the caller uses that memory). Positions in model
 * space. */
const mbc_q16_t *mbc_anim_positions(const mbc_anim *a);
const int16_t *mbc_anim_normals_q14(const mbc_anim *a);
/* The rest mesh (the model's, or the person's of mbc_anim_set_rest). */
const mbc_q16_t *mbc_anim_rest(const mbc_anim *a);
/* Room to build a new rest mesh in for mbc_anim_set_rest (12 bytes a
 * vertex, 8-byte aligned; *bytes says how many): the positions' array,
 * which mbc_anim_deform recomputes from the rest mesh. Writing it
 * invalidates mbc_anim_positions and mbc_anim_normals_q14 until the next
 * mbc_anim_set_rest or mbc_anim_deform (the decoder builds the person's
 * mesh there between renders). */
void *mbc_anim_scratch(mbc_anim *a, size_t *bytes);

#ifdef __cplusplus
}
#endif
#endif
