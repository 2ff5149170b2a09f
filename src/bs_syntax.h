/* Segment syntax of the bitstream payload (docs/bitstream.md "Segments"),
 * shared by the parser (bitstream.c) and the host writer (src/encoder/):
 * each function codes one syntax element in quantised integers through a
 * bs_io, with the context models and predictors of one packet. Decoding
 * checks indices against the model; value ranges are checked where the
 * parser dequantises (bs_value.c). */
#ifndef MBC_BS_SYNTAX_H
#define MBC_BS_SYNTAX_H

#include <stdint.h>
#include "bs_code.h"
#include "mbc/bitstream.h"

enum bs_seg_type {
    BS_SEG_END = 0, BS_SEG_AU = 1, BS_SEG_FEP = 2, BS_SEG_MOTION = 3,
    BS_SEG_REFRESH = 4, BS_SEG_SHAPE = 5, BS_SEG_TEXTURE = 6,
    BS_SEG_TYPES = 7             /* 7 is reserved: MBC_EUNSUPPORTED */
};

/* Motion channels in coding order and their groups (rotation, translation, scale). */
#define BS_CHANNELS 7
/* Event ticks above this are malformed: keeps tick * 1000 / 5 fps in 32 bits. */
#define BS_MAX_TICK ((1u << 24) + (1u << 20))
/* Longest time left of a transition at a refresh point (as event durations). */
#define BS_MAX_LEFT (1u << 20)

/* Context models of one packet: all start at p0 = 1/2, n = 0. Members are
 * mbc_bitmodel and structs of them only: bs_coder_init sets them as one array. */
typedef struct bs_ctx {
    mbc_bitmodel type[8];
    bs_uctx dt, dur, hold, fep_idx, misc, vgap;
    mbc_bitmodel same_dur;
    bs_sctx au_gap, au_first, au_next, fep_val;
    mbc_bitmodel mask[5], from_same[3];
    bs_sctx m_abs[3], m_delta[3];
    bs_sctx rf_au, rf_pose[3], rf_dst, rf_to[3];
    mbc_bitmodel rf_moving, rf_pmoving[3], rf_resting, rf_same_left;
    bs_uctx rf_left;
    bs_sctx disp;
    bs_sctx tex[2][3];          /* [layer > 0][G, R - G, B - G] */
} bs_ctx;

/* Predictors of one packet. */
typedef struct bs_pred {
    uint32_t tick;              /* start of the previous timed segment (packet time first) */
    uint32_t dur;               /* duration of the previous event (0 first) */
    int32_t last_au;            /* index of the previous AU event (-1 first) */
    int32_t fep_q;              /* previous FEP intensity (100 % first) */
    int32_t au_q[MBC_MODEL_MAX_AUS];
    uint8_t au_seen[MBC_MODEL_MAX_AUS];
    int32_t m_to[BS_CHANNELS];
    uint8_t m_seen[BS_CHANNELS];
    int32_t shape_vertex;       /* previous control vertex of the segment */
    uint32_t rf_left;           /* frames left of the previous moving AU (0 first) */
} bs_pred;

/* What the syntax needs from the session and the model. */
typedef struct bs_limits {
    uint32_t au_count, fep_count, vertex_count;
    uint32_t tex_pieces;        /* 0: the session has no texture */
    int32_t au_stat_q[MBC_MODEL_MAX_AUS]; /* stationary extensions, quantised */
    int32_t fep_full_q;         /* 100 %, quantised */
    int32_t neutral_q[BS_CHANNELS]; /* identity pose, quantised (scale 1.0) */
} bs_limits;

typedef struct bs_coder {
    bs_ctx ctx;
    bs_pred pred;
} bs_coder;

/* Quantised segment contents. */
typedef struct bs_face_q {
    uint32_t tick, dur, hold, index;
    int32_t q;                  /* value / AU step */
} bs_face_q;
typedef struct bs_motion_q {
    uint32_t tick, dur, mask;
    int32_t from[BS_CHANNELS], to[BS_CHANNELS];
} bs_motion_q;
/* A refresh point, or the part of one that carries AUs [au_first, au_first
 * + au_n) (the part with au_first 0 also carries the pose and the rest):
 * values quantised; `left` counts frames after the state's frame (0:
 * still), so a moving AU goes to au_dst, a moving channel to pose_to. */
typedef struct bs_refresh_q {
    uint32_t tick, au_first, au_n;
    int32_t au[MBC_MODEL_MAX_AUS], au_dst[MBC_MODEL_MAX_AUS];
    uint32_t au_left[MBC_MODEL_MAX_AUS];
    int32_t pose[BS_CHANNELS], pose_to[BS_CHANNELS];
    uint32_t pose_left[BS_CHANNELS];
    uint32_t resting, busy_left;
    uint32_t shape_gen, shape_pieces, tex_gen, tex_pieces;
} bs_refresh_q;
typedef struct bs_shape_q {
    uint32_t gen, count, piece, iterations, shift, controls;
} bs_shape_q;
typedef struct bs_tex_q {
    uint32_t gen, piece, step_y, step_c;
} bs_tex_q;

/* Channel c of a motion mask bit set: 0..2 rotation X/Y/Z, 3..5
 * translation x/y/z (one mask bit), 6 scale. */
static inline uint32_t bs_channel_bit(unsigned c)
{
    return c < 3 ? (1u << c) : c < 6 ? MBC_MOTION_TRANSLATE : MBC_MOTION_SCALE;
}
static inline unsigned bs_channel_group(unsigned c) { return c < 3 ? 0u : c < 6 ? 1u : 2u; }

/* Reset contexts and predictors: at the start of every packet's payload. */
void bs_coder_init(bs_coder *c, uint32_t packet_tick, const bs_limits *lim);

int bs_seg_type(bs_io *io, bs_coder *c, uint32_t *type);
int bs_seg_au(bs_io *io, bs_coder *c, const bs_limits *lim, bs_face_q *e);
int bs_seg_fep(bs_io *io, bs_coder *c, const bs_limits *lim, bs_face_q *e);
int bs_seg_motion(bs_io *io, bs_coder *c, const bs_limits *lim, bs_motion_q *e);
int bs_seg_refresh(bs_io *io, bs_coder *c, const bs_limits *lim, bs_refresh_q *r);
/* Shape: header, then `controls` times bs_shape_ctrl (vertex ascending). */
int bs_seg_shape(bs_io *io, bs_coder *c, const bs_limits *lim, bs_shape_q *s);
int bs_shape_ctrl(bs_io *io, bs_coder *c, const bs_limits *lim, uint32_t *vertex, int32_t d[3]);
/* Texture: header, then 16 samples of bs_tex_sample (raster order in the block). */
int bs_seg_texture(bs_io *io, bs_coder *c, const bs_limits *lim, bs_tex_q *t);
int bs_tex_sample(bs_io *io, bs_coder *c, unsigned layer, int32_t q[3]);

#endif
