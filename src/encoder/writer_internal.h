/* Private state of the bitstream writer (include/mbc/encoder/writer.h),
 * shared by bitstream_writer.c (packets, events, refresh points) and
 * pieces.c (model update and texture pieces). Host only. */
#ifndef MBC_WRITER_INTERNAL_H
#define MBC_WRITER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/encoder/writer.h"
#include "bs_quant.h"
#include "bs_syntax.h"
#include "rangeenc.h"

/* Facial / motion events per packet: half of the receiver's 32-entry
 * queues, so a receiver that feeds each packet at its time never fills them. */
#define WR_MAX_PER_PACKET (MBC_ANIM_QUEUE_LEN / 2)

/* The part of a packet under construction that a snapshot copies. */
typedef struct pkt_state {
    bs_reio io;
    bs_coder coder;
    uint32_t segments, controls;
} pkt_state;

typedef struct shape_piece {
    uint32_t first, count;       /* controls [first, first + count) */
} shape_piece;

typedef struct tex_piece {
    uint8_t step_y, step_c;
    int16_t q[16][3];
} tex_piece;

/* A segment to encode. */
typedef struct wseg {
    uint32_t type;               /* enum bs_seg_type */
    union {
        bs_face_q face;
        bs_motion_q motion;
        bs_refresh_q refresh;
        uint32_t piece;          /* shape or texture piece index */
    } u;
} wseg;

struct mbc_bsw {
    mbc_bsw_config cfg;
    mbc_bs_session sess;
    uint8_t session_raw[MBC_BS_SESSION_SIZE];
    bs_limits lim;
    mbc_bsw_output out;
    void *user;
    mbc_bsw_stats stats;
    /* packet being filled */
    int open, key;
    uint32_t tick;
    size_t head;
    uint8_t buf[MBC_BS_MAX_PACKET + 8]; /* + room for the flush bytes that finishing drops */
    pkt_state st;
    uint16_t seq;
    /* event order and refresh points */
    int have_last, refreshed;
    uint32_t last_tick, last_refresh_tick;
    /* the receiver's animation state, as the reference engine computes it
     * for a receiver that feeds each packet at its time */
    mbc_anim *sim;
    int rx_refresh;              /* the open packet carries a REFRESH part: AUs [rx_first, + rx_n) */
    uint32_t rx_first, rx_n;     /* (rx_first 0: the pose too) of rx_state */
    mbc_anim_state rx_state;     /* the refresh point as receivers dequantise it */
    uint32_t n_face, n_motion;   /* events of the open packet, as received */
    mbc_face_event rx_face[WR_MAX_PER_PACKET];
    mbc_motion_event rx_motion[WR_MAX_PER_PACKET];
    /* model update pieces */
    int have_shape;
    uint32_t shape_gen, shape_iter, shape_shift, shape_n, shape_count, shape_next;
    uint16_t *shape_vertex;
    int32_t (*shape_q)[3];
    shape_piece shape_pieces[MBC_BS_MAX_SHAPE_PIECES];
    /* texture pieces */
    int have_tex;
    uint32_t tex_gen, tex_total, tex_next, tex_first_done;
    tex_piece *tex;
    uint16_t *mirror;
    uint32_t car_next;           /* carousel cursor over shape then texture pieces */
};

/* bitstream_writer.c */
int wr_encode_seg(mbc_bsw *w, const wseg *s);
/* Bytes the packet would have if closed now (SIZE_MAX when it overflows). */
size_t wr_closed_size(const mbc_bsw *w);
/* A fresh coder as in an empty packet without session header: for sizing pieces. */
void wr_scratch_open(const mbc_bsw *w, pkt_state *st, uint8_t *buf, size_t cap);

/* pieces.c */
int wr_encode_shape_piece(mbc_bsw *w, pkt_state *st, uint32_t piece);
int wr_encode_tex_piece(mbc_bsw *w, pkt_state *st, uint32_t piece);
/* Next piece to send: 1 shape / 2 texture / 0 none; repeat allows the carousel. */
int wr_next_piece(const mbc_bsw *w, int repeat, uint32_t *index);
void wr_piece_sent(mbc_bsw *w, int kind, uint32_t index);
void wr_pieces_free(mbc_bsw *w);

#endif
