/* Bitstream parser of the receiver (docs/bitstream.md): packets with a CRC
 * and a sequence number, a session header, and range-coded segments that
 * carry animation events (mbc/anim.h), refresh points, the model update
 * (SPEC 4) and the spherical texture (SPEC 5) in pieces.
 *
 * Memory: the parser state is one flat block in caller memory, sized by
 * mbc_bs_parser_size() and set up by mbc_bs_parser_init(); no heap, no
 * float, no stdio. Work per packet is bounded by the packet size limit
 * (MBC_BS_MAX_PACKET) and the segment limit (MBC_BS_MAX_SEGMENTS).
 *
 * A packet is either applied whole or not at all: the parser decodes and
 * checks the whole packet first, and only then calls the sink and writes
 * texture or shape data. A rejected packet leaves the state unchanged, so a
 * receiver holds its last state and resynchronises at the next good one. */
#ifndef MBC_BITSTREAM_H
#define MBC_BITSTREAM_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/fixed.h"
#include "mbc/model.h"
#include "mbc/transform.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MBC_BS_VERSION_MAJOR 1
#define MBC_BS_VERSION_MINOR 0
#define MBC_BS_PACKET_HEADER 9      /* bytes before the payload (no session header) */
#define MBC_BS_SESSION_SIZE 24      /* bytes of a session header */
#define MBC_BS_CRC_SIZE 2
/* A packet with a session header equal to the one in force whose sequence
 * number lies more than this many behind the last accepted one is a sender
 * that restarted (a new session), not a packet that came late. */
#define MBC_BS_RESTART_GAP 32
#define MBC_BS_MIN_PACKET (MBC_BS_PACKET_HEADER + MBC_BS_CRC_SIZE)
#define MBC_BS_MAX_PACKET 1024      /* largest packet of the format, bytes */
#define MBC_BS_MAX_SEGMENTS 256     /* segments per packet (END not counted) */
#define MBC_BS_MAX_SHAPE_PIECES 64  /* pieces of one model update generation */
#define MBC_BS_MAX_CONTROLS 1024    /* shape control vertices per packet */
#define MBC_BS_SHAPE_Q_MAX 32767    /* |q| of a control displacement q 2^shift (16 bits) */
#define MBC_BS_TEX_MAX_W 512
#define MBC_BS_TEX_MAX_H 256
#define MBC_BS_TEX_LAYERS 4         /* layer 0: 1/8 resolution ... layer 3: full */
/* Texture pieces of a W x H map: (W/32)(H/32)(1 + 4 + 16 + 64). */
#define MBC_BS_TEX_MAX_PIECES ((MBC_BS_TEX_MAX_W / 32) * (MBC_BS_TEX_MAX_H / 32) * 85)

/* Former names of the sequence errors (now MBC_ESEQ / MBC_EDUP in mbc/error.h). */
#define MBC_BS_ESEQ MBC_ESEQ
#define MBC_BS_EDUP MBC_EDUP

/* Session header, as parsed (docs/bitstream.md "Session header"). */
typedef struct mbc_bs_session {
    uint8_t version_minor;
    uint8_t fps;                 /* session clock: one tick = one frame at fps (5..60) */
    uint16_t session_id;
    uint32_t model_id, model_crc; /* the generic model: mbc_model.model_id / .crc */
    uint16_t out_width, out_height; /* intended output size, pixels */
    uint16_t tex_width, tex_height; /* spherical texture size; 0 x 0: none */
    uint8_t au_step_q4;          /* AU / FEP value step, 1/16 percent */
    uint8_t rot_shift;           /* rotation step 2^rot_shift binary-angle units */
    uint8_t trans_shift;         /* translation step 2^trans_shift Q16.16 units */
    uint8_t scale_shift;         /* scale step 2^scale_shift Q16.16 units */
} mbc_bs_session;

/* The full state at a refresh point of tick T: the animation state of frame
 * max(T - 1, 0), the last frame a receiver fed from the start has computed
 * when it takes the packet (docs/bitstream.md §4), for mbc_anim_set_state. */
typedef struct mbc_bs_refresh {
    uint16_t au_first, au_n;     /* this part of the refresh point: AUs [au_first, au_first + au_n) */
    uint8_t has_pose;            /* the part with au_first 0: also the pose, the queue timers, the
                                    piece counts below (mbc_anim_set_state's with_pose) */
    mbc_anim_state state;        /* frames absolute, in session ticks */
    uint8_t shape_generation, tex_generation;
    uint16_t shape_pieces;       /* pieces in the current model update (0: none sent) */
    uint16_t tex_pieces;         /* texture pieces sent so far, in piece order */
} mbc_bs_refresh;

typedef struct mbc_bs_shape_piece {
    uint8_t generation, iterations; /* eq 4.1 sweeps of mbc_bs_shape_build() */
    uint16_t piece, count;       /* this piece of `count` */
    uint16_t controls;           /* control vertices in the piece */
    uint8_t applied;             /* 1: written to the sink's arrays */
} mbc_bs_shape_piece;

typedef struct mbc_bs_texture_piece {
    uint8_t generation, layer;   /* layer 0..3 (sample spacing 8 >> layer texels) */
    uint16_t piece;              /* number in piece order */
    uint16_t x, y, size;         /* texel rectangle written: size x size at (x, y) */
    uint8_t applied;             /* 1: written to the sink's texture */
} mbc_bs_texture_piece;

typedef struct mbc_bs_packet_info {
    uint16_t seq;
    uint16_t lost;               /* packets missing before this one (sequence gap) */
    uint32_t tick;               /* packet time, session ticks */
    uint8_t has_session;         /* carried a session header */
    uint8_t new_session;         /* ... which started a new session (state reset) */
    uint16_t segments;
} mbc_bs_packet_info;

enum mbc_bs_item_kind {
    MBC_BS_PACKET = 1,           /* first item of every accepted packet */
    MBC_BS_SESSION = 2,
    MBC_BS_FACE = 3,
    MBC_BS_MOTION = 4,
    MBC_BS_REFRESH = 5,
    MBC_BS_SHAPE = 6,
    MBC_BS_TEXTURE = 7
};

/* One parsed item. Times: `tick` in session ticks; the events carry the
 * same time in milliseconds, round(tick * 1000 / fps), ready for
 * mbc_anim_push_face() / mbc_anim_push_motion(). */
typedef struct mbc_bs_item {
    int kind;                    /* enum mbc_bs_item_kind */
    uint32_t tick;
    union {
        mbc_bs_packet_info packet;
        mbc_bs_session session;
        mbc_face_event face;
        mbc_motion_event motion;
        mbc_bs_refresh refresh;
        mbc_bs_shape_piece shape;
        mbc_bs_texture_piece texture;
    } u;
} mbc_bs_item;

/* Where parsed data goes. Every member may be zero/NULL. */
typedef struct mbc_bs_sink {
    void (*emit)(void *user, const mbc_bs_item *item);
    void *user;
    /* Spherical texture, RGB565 (R in bits 15..11), row-major, tex_width x
     * tex_height texels; written only when the size matches the session's. */
    uint16_t *texture;
    uint32_t tex_width, tex_height;
    /* Model update, for the loaded model's vertex count: per vertex its
     * control displacement as coded, q (3 int16_t; the displacement is
     * q 2^shift Q16.16 model units, |q| <= MBC_BS_SHAPE_Q_MAX) and its shift
     * (a nibble: bits 4 (v % 2) .. 4 (v % 2) + 3 of byte v / 2), and a
     * bitmap of which vertices are controls (bit v % 8 of byte v / 8): 6.6
     * bytes a vertex; input of mbc_bs_shape_build(). */
    int16_t *shape_ctrl_q;
    uint8_t *shape_shift;
    uint8_t *shape_mask;
} mbc_bs_sink;

typedef struct mbc_bs_parser mbc_bs_parser; /* opaque */

/* Bytes of parser state for textures of up to tex_width x tex_height
 * texels (the texture-piece bitmap, one bit a piece, is most of what
 * depends on it; 0 beyond MBC_BS_TEX_MAX_W x MBC_BS_TEX_MAX_H), and for
 * the largest texture. */
size_t mbc_bs_parser_size_tex(unsigned tex_width, unsigned tex_height);
size_t mbc_bs_parser_size(void);
/* Set up a parser in caller memory (aligned for uint32_t) for model m,
 * which must stay loaded. The size sets the texture pieces it can track:
 * the pieces of a session texture with more are checked and not applied
 * (sink.texture is left alone). Errors: MBC_EINVAL, MBC_ESMALL. */
int mbc_bs_parser_init(mbc_bs_parser *p, size_t size, const mbc_model *m);
/* Parse one packet of exactly len bytes. Returns MBC_OK (the packet was
 * applied: items emitted, sink data written) or a negative code, and then
 * nothing was applied: MBC_ETRUNC, MBC_EMAGIC, MBC_EVERSION, MBC_EPACKET,
 * MBC_ECRC, MBC_EHEADER, MBC_EMODEL, MBC_ESTATE (no session header seen
 * yet), MBC_ESEQ, MBC_EDUP, MBC_EINDEX, MBC_EVALUE, MBC_ECOUNT,
 * MBC_ELIMIT, MBC_EUNSUPPORTED (segment type unknown to this version). */
int mbc_bs_parse_packet(mbc_bs_parser *p, const uint8_t *data, size_t len, const mbc_bs_sink *sink);
/* Session in force (MBC_ESTATE before the first session header). */
int mbc_bs_parser_session(const mbc_bs_parser *p, mbc_bs_session *s);
/* Texture pieces present in the sink's texture (current generation). */
uint32_t mbc_bs_parser_tex_pieces(const mbc_bs_parser *p);
/* Length of the packet at the start of a byte stream (a .mbs file is
 * packets back to back): its length field, after checking the first byte
 * and the field's range; or MBC_ETRUNC, MBC_EMAGIC, MBC_EVERSION, MBC_EPACKET. */
int mbc_bs_packet_length(const uint8_t *data, size_t len);

/* Sequence number and time (session ticks) of a packet whose framing,
 * length and CRC check out; nothing else is decoded or changed. The
 * packet's own error code otherwise (as mbc_bs_parse_packet). */
int mbc_bs_packet_peek(const uint8_t *data, size_t len, uint16_t *seq, uint32_t *tick);

/* Model update (SPEC 4, eq 4.1): out = generic vertices + displacement r,
 * where r = q 2^shift at control vertices (the sink's arrays) and the
 * others are swept `iterations`
 * times in ascending vertex order (Gauss-Seidel), each
 *   r_m = round(sum_k r_n(k) * w_k / 32768)
 * over the model's neighbour list (weights of eq 4.2-4.3, Q1.15), all
 * integer and bit exact; out_xyz_q16 (3 * vertex_count) doubles as the
 * sweep's working array. Results are clamped inside the model coordinate
 * range. Work: iterations x neighbour entries. MBC_OK or MBC_EINVAL. */
int mbc_bs_shape_build(const mbc_model *m, const int16_t *ctrl_q, const uint8_t *shift,
                       const uint8_t *mask, uint32_t iterations, mbc_q16_t *out_xyz_q16);

/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no xorout):
 * mbc_bs_crc16("123456789", 9) == 0x29B1. */
uint16_t mbc_bs_crc16(const uint8_t *p, size_t n);

#ifdef __cplusplus
}
#endif
#endif
