/* One fuzz input through the whole decoder (mbc_decoder_*: parser,
 * animation engine, transformation, renderer); shared by the libFuzzer
 * target fuzz_decoder.c and the crashers replay in test_fuzz_replay.c.
 * Host only.
 *
 * Input: one mode byte, then records of a 2-byte little-endian length L
 * and L bytes, each fed as one packet (copied into a heap buffer of
 * exactly L bytes, so an overread is seen by ASan / valgrind).
 *   mode bit 0: model: 0 octa.mbm, 1 generic_head.mbm
 *   mode bit 1: start with a valid session packet for the model
 *   mode bit 2: that session has a 256 x 128 texture (else none)
 *   mode bit 3: repair each packet's first byte, length field and CRC, so
 *               that mutations reach the payload decoder
 *   mode bits 4-5: frames advanced after each packet (0..3); the last one is
 *               rendered (up to FUZZ_DEC_MAX_RENDERS pictures an input)
 *   mode bit 6: render in bands of 8 lines through the band callback
 *               (else whole frames); a frame's first band is rendered before
 *               the next packet is fed, the others after it (odd packets) or
 *               never (even ones: the next advance ends the frame)
 *   mode bit 7: RGB888 output with the bilinear filter (else RGB565, nearest)
 * At most FUZZ_DEC_MAX_PACKETS packets; one frame before the first and two
 * after the last (the last rendered). */
#ifndef MBC_FUZZ_DECODER_HARNESS_H
#define MBC_FUZZ_DECODER_HARNESS_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/bitstream.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/render.h"

#define FUZZ_DEC_MAX_PACKETS 64
#define FUZZ_DEC_W 48
#define FUZZ_DEC_H 32
#define FUZZ_DEC_BAND 8
#define FUZZ_DEC_MAX_RENDERS 12

typedef struct fuzz_dec_ctx {
    mbc_decoder *d;
    uint32_t sum;
    unsigned bands, renders;
    int split, pending;         /* band mode: a frame's bands around the next packet */
} fuzz_dec_ctx;

static void fuzz_dec_put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void fuzz_dec_band(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y, unsigned lines)
{
    fuzz_dec_ctx *c = (fuzz_dec_ctx *)user;
    const uint8_t *p = (const uint8_t *)pixels;
    size_t i;
    /* read every pixel byte the renderer handed over (uninitialised bytes show in valgrind) */
    for (i = 0; i < stride * lines; i++)
        c->sum += p[i];
    c->sum += y;
    c->bands++;
    mbc_render_band_done(mbc_decoder_renderer(c->d), buf);
}

static void fuzz_dec_session(const mbc_model *m, int tex, uint8_t pkt[MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE])
{
    uint8_t *s = pkt + MBC_BS_PACKET_HEADER;
    size_t len = MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE;
    memset(pkt, 0, len);
    pkt[0] = 0xB1;
    pkt[1] = 1;
    fuzz_dec_put16(pkt + 2, (uint32_t)len);
    memcpy(s, "MBCS", 4);
    s[5] = 25;
    fuzz_dec_put16(s + 6, 7);
    fuzz_dec_put16(s + 8, m->model_id);
    fuzz_dec_put16(s + 10, m->model_id >> 16);
    fuzz_dec_put16(s + 12, m->crc);
    fuzz_dec_put16(s + 14, m->crc >> 16);
    fuzz_dec_put16(s + 16, 176);
    fuzz_dec_put16(s + 18, 144);
    s[20] = tex ? 0x87 : 0;
    s[21] = 16;
    s[22] = 0x6A;
    s[23] = 0x80;
    fuzz_dec_put16(pkt + len - 2, mbc_bs_crc16(pkt, len - 2));
}

/* Advance n frames and render the last one (at most FUZZ_DEC_MAX_RENDERS
 * pictures an input: rendering is most of the time an input takes). */
static int fuzz_dec_frames(fuzz_dec_ctx *c, unsigned n)
{
    unsigned i;
    int rc;
    for (i = 0; i < n; i++) {
        mbc_decoder_advance(c->d);    /* (ends a pending frame) */
        c->pending = 0;
    }
    if (n && c->renders < FUZZ_DEC_MAX_RENDERS) {
        c->renders++;
        if (!c->split)
            return mbc_decoder_render(c->d);
        if ((rc = mbc_decoder_render_begin(c->d)) != MBC_OK)
            return rc;
        rc = mbc_render_band(mbc_decoder_renderer(c->d));
        c->pending = rc == MBC_OK;
        return rc == MBC_OK || rc == MBC_RENDER_DONE ? MBC_OK : rc;
    }
    return MBC_OK;
}

/* The rest of a pending frame's bands. */
static int fuzz_dec_finish(fuzz_dec_ctx *c)
{
    int rc = MBC_OK;
    if (c->pending)
        while ((rc = mbc_render_band(mbc_decoder_renderer(c->d))) == MBC_OK)
            ;
    c->pending = 0;
    return rc == MBC_RENDER_DONE || rc == MBC_OK ? MBC_OK : rc;
}

/* Returns the number of packets accepted, or a negative code when a call
 * that must succeed did not (a finding: the caller aborts). */
static int fuzz_decoder_one(const mbc_model *const models[2], const uint8_t *data, size_t size)
{
    const mbc_model *m;
    mbc_decoder_config cfg;
    fuzz_dec_ctx ctx;
    size_t pos = 1, dsize;
    unsigned mode, frames;
    void *mem = NULL, *buf0 = NULL, *buf1 = NULL;
    int accepted = 0, count = 0, rc;
    if (size < 1)
        return 0;
    mode = data[0];
    m = models[mode & 1];
    if (!m || !m->base)
        return 0;
    frames = (mode >> 4) & 3u;
    memset(&cfg, 0, sizeof cfg);
    cfg.width = FUZZ_DEC_W;
    cfg.height = FUZZ_DEC_H;
    cfg.band_lines = (mode & 0x40) ? FUZZ_DEC_BAND : FUZZ_DEC_H;
    cfg.format = (mode & 0x80) ? MBC_PIX_RGB888 : MBC_PIX_RGB565;
    cfg.bilinear = (mode & 0x80) ? 1 : 0;
    cfg.tex_width = 256;
    cfg.tex_height = 128;
    memset(&ctx, 0, sizeof ctx);
    ctx.split = (mode & 0x40) != 0;
    dsize = mbc_decoder_size(m, &cfg);
    rc = MBC_EINVAL;
    if (!dsize || !(mem = malloc(dsize)))
        goto done;
    if ((rc = mbc_decoder_init(&ctx.d, mem, dsize, m, &cfg)) != MBC_OK)
        goto done;
    {
        size_t px = (cfg.format == MBC_PIX_RGB888 ? 3u : 2u), stride = FUZZ_DEC_W * px;
        if (mode & 0x40) {
            buf0 = malloc(stride * FUZZ_DEC_BAND);
            buf1 = malloc(stride * FUZZ_DEC_BAND);
            rc = buf0 && buf1 ? mbc_decoder_set_output(ctx.d, buf0, buf1, stride, 0, fuzz_dec_band, &ctx)
                              : MBC_EINVAL;
        } else {
            buf0 = malloc(stride * FUZZ_DEC_H);
            rc = buf0 ? mbc_decoder_set_output(ctx.d, buf0, NULL, stride, 1, NULL, NULL) : MBC_EINVAL;
        }
        if (rc != MBC_OK)
            goto done;
    }
    if (mode & 2) {
        uint8_t sp[MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE];
        fuzz_dec_session(m, (mode & 4) != 0, sp);
        accepted += mbc_decoder_feed(ctx.d, sp, sizeof sp) == MBC_OK;
    }
    if ((rc = fuzz_dec_frames(&ctx, 1)) != MBC_OK)
        goto done;
    while (pos + 2 <= size && count++ < FUZZ_DEC_MAX_PACKETS) {
        size_t n = (size_t)data[pos] | ((size_t)data[pos + 1] << 8);
        uint8_t *pkt;
        pos += 2;
        if (n > size - pos)
            n = size - pos;
        pkt = (uint8_t *)malloc(n ? n : 1);
        if (!pkt)
            break;
        memcpy(pkt, data + pos, n);
        if ((mode & 8) && n >= MBC_BS_MIN_PACKET && n <= MBC_BS_MAX_PACKET) {
            pkt[0] = 0xB1;
            pkt[1] &= 1;
            if (n < MBC_BS_MIN_PACKET + MBC_BS_SESSION_SIZE)
                pkt[1] = 0;
            fuzz_dec_put16(pkt + 2, (uint32_t)n);
            fuzz_dec_put16(pkt + n - 2, mbc_bs_crc16(pkt, n - 2));
        }
        rc = mbc_decoder_feed(ctx.d, pkt, n);
        free(pkt);
        accepted += rc == MBC_OK;
        pos += n;
        if ((count & 1) && (rc = fuzz_dec_finish(&ctx)) != MBC_OK)
            goto done;
        if ((rc = fuzz_dec_frames(&ctx, frames)) != MBC_OK)
            goto done;
    }
    if ((rc = fuzz_dec_frames(&ctx, 2)) == MBC_OK)
        rc = fuzz_dec_finish(&ctx);
done:
    free(mem);
    free(buf0);
    free(buf1);
    return rc != MBC_OK ? rc : accepted;
}

#endif
