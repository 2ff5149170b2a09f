/* Bitstream writer (host only, src/encoder/, library libmbc_enc.a; never in
 * the receiver build): turns timed animation events, a model update and a
 * texture into packets of at most max_packet bytes (docs/bitstream.md).
 *
 * Events must come in non-decreasing start time (faces and motions on one
 * timeline). Packets go out through a callback as soon as they are full,
 * when the next event lies more than max_span_ms after the packet's time,
 * or on mbc_bsw_flush(). A packet that starts at least refresh_ms after the
 * last refresh point carries the session header and a REFRESH segment (the
 * writer runs the reference animation engine on what it sent to know the
 * receiver's state). Model update and texture pieces fill the room left in
 * packets and can be sent on their own with mbc_bsw_send_pieces(); with
 * carousel set they are repeated for receivers that joined late. */
#ifndef MBC_ENCODER_WRITER_H
#define MBC_ENCODER_WRITER_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/anim.h"
#include "mbc/bitstream.h"
#include "mbc/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mbc_bsw_config {
    const mbc_model *model;      /* the generic model both sides hold */
    uint16_t session_id;
    uint8_t fps;                 /* session clock, 5..60 */
    uint16_t out_width, out_height;
    uint16_t tex_width, tex_height; /* 0 x 0: no texture; else 2^5..2^9 x 2^5..2^8 */
    uint32_t max_packet;         /* bytes, 50..MBC_BS_MAX_PACKET */
    uint8_t au_step_q4;          /* quality knob: AU / FEP value step, 1/16 % (16 = 1 %) */
    uint8_t rot_shift, trans_shift, scale_shift; /* motion steps, 2^shift units */
    uint32_t refresh_ms;         /* refresh point period (0: first packet only) */
    uint32_t max_span_ms;        /* events in one packet start within this span */
    uint8_t carousel;            /* repeat model / texture pieces */
} mbc_bsw_config;

typedef struct mbc_bsw_stats {
    uint32_t packets, bytes;     /* all output */
    uint32_t overhead_bytes;     /* packet headers, session headers and CRCs */
    uint32_t events, refreshes, shape_pieces, tex_pieces; /* segments written */
} mbc_bsw_stats;

typedef void (*mbc_bsw_output)(void *user, const uint8_t *packet, size_t len);
typedef struct mbc_bsw mbc_bsw;  /* opaque, on the heap */

/* Defaults: 25 fps, 176 x 144, no texture, 100-byte packets, 1 % AU step,
 * rotation step 2^6 (0.35 degree), translation 2^10 (1/64 unit), scale 2^8,
 * refresh every 2 s, 1 s span, carousel on. */
void mbc_bsw_default_config(mbc_bsw_config *c, const mbc_model *m);
/* NULL when the configuration is invalid or memory runs out. */
mbc_bsw *mbc_bsw_new(const mbc_bsw_config *c, mbc_bsw_output out, void *user);
void mbc_bsw_free(mbc_bsw *w);

/* Queue an event (quantised as documented). MBC_EVALUE for a start before
 * the previous event's, MBC_EINDEX for an AU / FEP the model lacks. */
int mbc_bsw_face(mbc_bsw *w, const mbc_face_event *e);
int mbc_bsw_motion(mbc_bsw *w, const mbc_motion_event *e);
/* Close the packet being filled (after adding pending pieces that fit). */
int mbc_bsw_flush(mbc_bsw *w);

/* Model update: n control vertices (ascending, distinct) with their
 * displacements (Q16.16 model units), quantised to 2^shift Q16 units, to
 * be spread with `iterations` sweeps. Starts a new generation. MBC_EVALUE
 * when a quantised displacement q needs more than 16 bits (|q| >
 * MBC_BS_SHAPE_Q_MAX: a larger shift fits it) or leaves the model range. */
int mbc_bsw_set_shape(mbc_bsw *w, const uint16_t *vertex, const mbc_q16_t (*disp_q16)[3],
                      uint32_t n, uint32_t iterations, uint32_t shift);
/* Texture: tex_width x tex_height RGB888 texels (row-major), coded with
 * the luma / chroma steps (1..63; coarsened per piece if a piece would not
 * fit a packet). Starts a new generation. `mirror`, if not NULL, receives
 * the RGB565 texture a receiver reconstructs from all pieces. */
int mbc_bsw_set_texture(mbc_bsw *w, const uint8_t *rgb888, uint32_t step_y, uint32_t step_c,
                        uint16_t *mirror);
/* Pending pieces (0 with the carousel once everything went out once). */
uint32_t mbc_bsw_pieces_pending(const mbc_bsw *w);
/* Emit up to max_packets packets of pieces only, stamped now_ms. */
int mbc_bsw_send_pieces(mbc_bsw *w, uint32_t now_ms, uint32_t max_packets);

void mbc_bsw_get_stats(const mbc_bsw *w, mbc_bsw_stats *s);

#ifdef __cplusplus
}
#endif
#endif
