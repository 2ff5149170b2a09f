/* The mbc decoder: the receiver's one entry point. It takes packets of the
 * bitstream (docs/bitstream.md), keeps the person's model, texture and
 * animation state, advances time frame by frame, and renders frames or
 * bands through the rendering engine. It joins the three engines of
 * SPEC 1: transformation, animation and rendering.
 *
 * Memory: one flat block in caller memory: mbc_decoder_size() bytes (8-byte
 * aligned) set up by mbc_decoder_init(). No heap, no float, no stdio.
 *
 * Loss: a packet that fails its checks changes nothing (the decoder holds
 * its last state); the next good packet is applied; a refresh point
 * restores the full animation state.
 *
 * Typical loop, at the session's frame rate: a packet of time T is fed
 * after frame T - 1 and before frame T is computed (docs/bitstream.md §4;
 * mbc_bs_packet_peek() reads T), so frame f takes the packets with T <= f:
 *   while (next packet's T <= f) mbc_decoder_feed(d, pkt, len);
 *   mbc_decoder_advance(d);     (computes frame f)
 *   mbc_decoder_render(d);      (bands go to the display callback)  */
#ifndef MBC_DECODER_H
#define MBC_DECODER_H

#include <stddef.h>
#include <stdint.h>
#include "mbc/model.h"
#include "mbc/render.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mbc_decoder mbc_decoder;   /* opaque */

typedef struct mbc_decoder_config {
    uint16_t width, height;        /* output size in pixels */
    uint16_t band_lines;           /* lines per band (height: whole-frame rendering) */
    uint8_t format;                /* output pixels: enum mbc_pixel_format */
    uint8_t bilinear;              /* 1: bilinear texture filter, 0: nearest */
    uint16_t tex_width, tex_height; /* largest texture accepted (powers of two), e.g. 256 x 128 */
    uint8_t fovy_deg;              /* vertical field of view, 10..90 degrees (0: 30, the
                                      shared benchmark's); the head's centre is 6.2 units away */
} mbc_decoder_config;

typedef struct mbc_decoder_stats {
    uint32_t packets;              /* accepted */
    uint32_t rejected;             /* failed a check (CRC, length, sequence, ...) */
    uint32_t lost;                 /* missing from the sequence numbers */
    uint32_t frames;               /* mbc_decoder_advance calls */
    uint32_t bytes;                /* of accepted packets */
    uint32_t events_dropped;       /* animation queue full */
    int32_t last_error;            /* code of the last rejected packet, or MBC_OK */
    uint8_t has_session;           /* a session header was accepted */
    uint16_t tex_pieces;           /* texture pieces received */
} mbc_decoder_stats;

/* Bytes of decoder state for model m and this configuration (0 if invalid). */
size_t mbc_decoder_size(const mbc_model *m, const mbc_decoder_config *cfg);
/* Set up a decoder in mem (>= mbc_decoder_size bytes, 8-byte aligned) for
 * model m, which must stay loaded. The picture starts as the untextured
 * generic head at rest. MBC_EINVAL, MBC_ESMALL, MBC_EALIGN. */
int mbc_decoder_init(mbc_decoder **out, void *mem, size_t size, const mbc_model *m,
                     const mbc_decoder_config *cfg);
/* Local control, without a bitstream (a receiver's own buttons, a host
 * preview, firmware with a texture in flash): set the texture (RGB565,
 * copied; w x h powers of two within the configured maximum) and reach
 * the animation engine to queue events directly. MBC_EINVAL otherwise. */
int mbc_decoder_set_texture(mbc_decoder *d, const uint16_t *rgb565, unsigned w, unsigned h);
struct mbc_anim *mbc_decoder_anim(mbc_decoder *d);

/* Feed one packet (exactly len bytes). MBC_OK, or the parser's error code
 * (the packet was not applied; see mbc/bitstream.h). Work: bounded by the
 * packet size, plus one model rebuild when a model update completes. */
int mbc_decoder_feed(mbc_decoder *d, const uint8_t *packet, size_t len);
/* Advance one frame of time: eq 6.1-6.2, the queues, the deformation. */
void mbc_decoder_advance(mbc_decoder *d);
/* Where frames go: see mbc_render_set_output() (buffers of band_lines rows,
 * or one whole frame with whole_frame = 1). */
int mbc_decoder_set_output(mbc_decoder *d, void *buf0, void *buf1, size_t stride, int whole_frame,
                           mbc_render_band_fn fn, void *user);
/* Render the current frame, every band (synchronous displays). MBC_OK or
 * MBC_ESTATE (no output set, or a band buffer stays busy). */
int mbc_decoder_render(mbc_decoder *d);
/* Asynchronous displays: start the frame, then call mbc_render_band() on
 * mbc_decoder_renderer(d) until it returns MBC_RENDER_DONE. Packets may be
 * fed between the bands; texture pieces show in the bands drawn after them.
 * A packet that completes a model update or starts a new session, and
 * mbc_decoder_advance, end a frame that is still being rendered: its
 * remaining bands are not drawn (the next mbc_render_band says
 * MBC_RENDER_DONE), because the animation engine deforms into the
 * renderer's vertex cache and band memory (docs/porting.md). Deforming
 * through mbc_decoder_anim() during a frame is not allowed for the same
 * reason, and mbc_anim_positions(mbc_decoder_anim(d)) is valid only from an
 * advance to the next render's first band. A render always shows the
 * current state (rendering it twice deforms again; a refresh point's state
 * shows at the next render, without an advance). */
int mbc_decoder_render_begin(mbc_decoder *d);
mbc_render *mbc_decoder_renderer(mbc_decoder *d);
void mbc_decoder_get_stats(const mbc_decoder *d, mbc_decoder_stats *s);
/* Frame rate of the session (25 before the first session header). */
uint32_t mbc_decoder_fps(const mbc_decoder *d);

#ifdef __cplusplus
}
#endif
#endif
