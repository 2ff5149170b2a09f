/* Benchmark (not a test): instructions per frame of the whole receiver on
 * the generic head: decoder advance (animation + transformation) and
 * rendering with a 256x128 RGB565 spherical texture, while the head goes
 * through every expression and turns. Run under callgrind with
 * --toggle-collect=bench_frame; prints FRAMES for scripts/bench.py.
 *   bench_head MODEL.mbm [WxH] [nearest|bilinear] [band_lines] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/anim.h"
#include "mbc/decoder.h"
#include "mbc/error.h"
#include "support/testutil.h"

#define FRAMES 100
#define TEX_W 256
#define TEX_H 128

__attribute__((noinline)) int bench_frame(mbc_decoder *d);
__attribute__((noinline)) int bench_frame(mbc_decoder *d)
{
    mbc_decoder_advance(d);
    return mbc_decoder_render(d);
}

/* A display that takes each band at once (what a synchronous SPI write does). */
static void on_band(void *user, unsigned b, const void *px, size_t stride, unsigned y, unsigned lines)
{
    (void)px;
    (void)stride;
    (void)y;
    (void)lines;
    mbc_render_band_done(mbc_decoder_renderer((mbc_decoder *)user), b);
}

/* Skin-like gradient with darker bands: texture cost does not depend on content. */
static void make_texture(uint16_t *t)
{
    int x, y;
    for (y = 0; y < TEX_H; y++)
        for (x = 0; x < TEX_W; x++) {
            int r = 200 + (x & 31), g = 150 + (y & 63), b = 120 + ((x ^ y) & 31);
            t[y * TEX_W + x] = (uint16_t)(((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3));
        }
}

int main(int argc, char **argv)
{
    char path[512];
    size_t len;
    uint8_t *buf = tu_read_file(argc > 1 ? argv[1] : tu_model_path("generic_head.mbm", path, sizeof path), &len);
    unsigned w = 176, h = 144, band = 16, i, f;
    mbc_decoder_config cfg;
    mbc_model m;
    mbc_decoder *d;
    mbc_motion_event turn;
    uint16_t *tex = malloc(TEX_W * TEX_H * 2), *bands;
    void *mem;
    size_t size;
    if (argc > 2 && sscanf(argv[2], "%ux%u", &w, &h) != 2)
        return 2;
    if (argc > 4)
        band = (unsigned)atoi(argv[4]);
    memset(&cfg, 0, sizeof cfg);
    cfg.width = (uint16_t)w;
    cfg.height = (uint16_t)h;
    cfg.band_lines = (uint16_t)(band > h ? h : band);
    cfg.format = MBC_PIX_RGB565;
    cfg.bilinear = (uint8_t)(argc > 3 && !strcmp(argv[3], "bilinear"));
    cfg.tex_width = TEX_W;
    cfg.tex_height = TEX_H;
    if (!buf || !tex || mbc_model_load(&m, buf, len, 0) != MBC_OK || !(size = mbc_decoder_size(&m, &cfg)))
        return 1;
    mem = malloc(size);
    bands = malloc((size_t)w * cfg.band_lines * 2 * 2);
    make_texture(tex);
    if (!mem || !bands || mbc_decoder_init(&d, mem, size, &m, &cfg) != MBC_OK ||
        mbc_decoder_set_texture(d, tex, TEX_W, TEX_H) != MBC_OK)
        return 1;
    if (mbc_decoder_set_output(d, bands, bands + (size_t)w * cfg.band_lines, (size_t)w * 2, 0, on_band, d) != MBC_OK)
        return 1;
    for (i = 0; i < m.fep_count; i++) {
        mbc_face_event e = { 0, 300, 300, MBC_FACE_FEP, 0, 0, 100 * 65536 };
        e.start_ms = 600 * i;
        e.index = (uint16_t)i;
        mbc_anim_push_face(mbc_decoder_anim(d), &e);
    }
    memset(&turn, 0, sizeof turn);
    mbc_pose_identity(&turn.from);
    turn.to = turn.from;
    turn.duration_ms = 4000;
    turn.mask = MBC_MOTION_ROT_Y | MBC_MOTION_ROT_X;
    turn.from.rot[1] = -3641;
    turn.to.rot[1] = 3641;
    turn.to.rot[0] = 1820;
    mbc_anim_push_motion(mbc_decoder_anim(d), &turn);
    for (f = 0; f < FRAMES; f++)
        if (bench_frame(d) != MBC_OK)
            return 1;
    printf("FRAMES %d\n", FRAMES);
    free(bands);
    free(mem);
    free(tex);
    free(buf);
    return 0;
}
