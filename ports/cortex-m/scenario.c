/* Firmware workload: the receiver decodes the demo bitstream held in flash
 * (script + spherical texture, written by mbc-enc at build time) with the
 * generic head from flash (or, built with FW_MODEL_C3, CANDIDE-3 and the
 * same script for it), and renders every frame at QCIF in bands of
 * FW_BAND lines, RGB565, through the display callback. The CRC of each
 * frame's pixels is reported; instructions exclude the CRC itself. */
#include "scenario.h"

#include "mbc/bitstream.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/render.h"
#include "crc32.h"
#include "fw_stream.h"
#if defined(FW_MODEL_C3)
#include "fw_model.h"                 /* CANDIDE-3 (ports/cortex-m/cortex-m.mk) */
#define FW_MODEL fw_model
#define FW_MODEL_SIZE fw_model_size
#else
#include "generic_head_model.h"
#define FW_MODEL mbc_model_generic_head
#define FW_MODEL_SIZE mbc_model_generic_head_size
#endif

#define FW_W 176
#define FW_H 144
#define FW_BAND 8
/* mbc_decoder_size() at QCIF in FW_BAND-line bands, 256x128 texture, the
 * default set-up cache (MBC_RENDER_SETUP_CACHE): on 64-bit hosts (pointers
 * in the state), on 32-bit ones (armhf), and on the firmware, built with
 * MBC_MODEL_MAX_AUS 32 (cortex-m.mk). The run fails if the block is too
 * small or more than FW_DECODER_SLACK too big, so the RAM figure stays the
 * decoder's. */
#if UINTPTR_MAX > 0xFFFFFFFFu
#define FW_DECODER_BYTES_GH 107016u
#define FW_DECODER_BYTES_C3 88792u
#elif MBC_MODEL_MAX_AUS == 32
#define FW_DECODER_BYTES_GH 105872u
#define FW_DECODER_BYTES_C3 87648u
#else
#define FW_DECODER_BYTES_GH 106672u
#define FW_DECODER_BYTES_C3 88448u
#endif
#if defined(FW_MODEL_C3)
#define FW_DECODER_BYTES FW_DECODER_BYTES_C3
#else
#define FW_DECODER_BYTES FW_DECODER_BYTES_GH
#endif
#define FW_DECODER_SLACK 64u
#define FW_TAIL_FRAMES 12

static uint64_t decoder_mem[FW_DECODER_BYTES / 8];     /* 8-byte aligned */
static uint16_t band_buf[2][FW_W * FW_BAND];

typedef struct frame_ctx {
    const fw_platform *p;
    mbc_decoder *d;
    uint32_t crc, crc_instructions;
} frame_ctx;

static uint32_t now(const fw_platform *p) { return p->instructions ? p->instructions(p->ctx) : 0; }

/* The "display": checksum the band, then hand the buffer back at once. */
static void on_band(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y, unsigned lines)
{
    frame_ctx *c = (frame_ctx *)user;
    uint32_t t0 = now(c->p), row;
    (void)y;
    for (row = 0; row < lines; row++) {
        const uint16_t *px = (const uint16_t *)(const void *)((const uint8_t *)pixels + row * stride);
        uint32_t x;
        for (x = 0; x < FW_W; x++) {
            uint8_t b[2];
            b[0] = (uint8_t)px[x];
            b[1] = (uint8_t)(px[x] >> 8);
            c->crc = mbc_crc32(c->crc, b, 2);
        }
    }
    c->crc_instructions += now(c->p) - t0;
    mbc_render_band_done(mbc_decoder_renderer(c->d), buf);
}

int fw_scenario_run(const fw_platform *p)
{
    static const mbc_decoder_config cfg = { FW_W, FW_H, FW_BAND, MBC_PIX_RGB565, 0, 256, 128, 0 };
    mbc_model m;
    frame_ctx ctx;
    size_t off = 0;
    uint32_t f, last_tick = 0, pending_tick = 0;
    int err, have_pending = 0;
    if ((err = mbc_model_load(&m, FW_MODEL, FW_MODEL_SIZE, 0)) != MBC_OK)
        return err;
    if (mbc_decoder_size(&m, &cfg) == 0 || mbc_decoder_size(&m, &cfg) > sizeof decoder_mem)
        return MBC_ESMALL;
    if (sizeof decoder_mem > mbc_decoder_size(&m, &cfg) + FW_DECODER_SLACK)
        return MBC_ELIMIT;            /* FW_DECODER_BYTES is out of date */
    if ((err = mbc_decoder_init(&ctx.d, decoder_mem, sizeof decoder_mem, &m, &cfg)) != MBC_OK)
        return err;
    ctx.p = p;
    if ((err = mbc_decoder_set_output(ctx.d, band_buf[0], band_buf[1], FW_W * 2, 0, on_band, &ctx)) != MBC_OK)
        return err;
    /* the stream's last tick tells when to stop */
    while (off < fw_stream_size) {
        int len = mbc_bs_packet_length(fw_stream + off, fw_stream_size - off);
        uint16_t seq;
        if (len <= 0 || mbc_bs_packet_peek(fw_stream + off, (size_t)len, &seq, &last_tick) != MBC_OK)
            return MBC_EPACKET;
        off += (size_t)len;
    }
    off = 0;
    for (f = 0; f <= last_tick + FW_TAIL_FRAMES; f++) {
        uint32_t t0 = now(p), t1;
        /* feed every packet whose time has come (as a radio receiver would) */
        for (;;) {
            int len;
            uint16_t seq;
            if (off >= fw_stream_size)
                break;
            len = mbc_bs_packet_length(fw_stream + off, fw_stream_size - off);
            if (!have_pending && (len <= 0 || mbc_bs_packet_peek(fw_stream + off, (size_t)len, &seq,
                                                                 &pending_tick) != MBC_OK))
                return MBC_EPACKET;
            have_pending = 1;
            if (pending_tick > f)
                break;
            if ((err = mbc_decoder_feed(ctx.d, fw_stream + off, (size_t)len)) != MBC_OK)
                return err;
            off += (size_t)len;
            have_pending = 0;
        }
        if (f == 0)
            continue;                 /* frame 0: the session set-up packets only */
        ctx.crc = 0;
        ctx.crc_instructions = 0;
        mbc_decoder_advance(ctx.d);
        if ((err = mbc_decoder_render(ctx.d)) != MBC_OK)
            return err;
        t1 = now(p);
        p->frame_done(p->ctx, f, ctx.crc, t1 - t0 - ctx.crc_instructions);
    }
    return MBC_OK;
}
