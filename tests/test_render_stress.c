/* Random stress of the rendering engine's API: cameras up to the limits
 * (F up to 256 D, fovy up to 179 degrees), output sizes, band heights,
 * strides, every mode, textures of every allowed size, meshes from tiny to
 * far beyond the guard band, crossing the near plane, degenerate and
 * repeated indices, seam and pole flags. The sanitizer builds of this test
 * (make test-c-sanitize) catch undefined behaviour and out-of-bounds
 * accesses; every build checks that nearest unlit frames hold only texels
 * and the clear colour, and that the calls keep their contracts. It found
 * the wrapped depth gradient of docs/rendering.md (session 6).
 *
 * It prints a hash of every frame's pixels: tests/render_soft.mk builds it
 * a second time with the renderer's 32-bit-core division paths
 * (MBC_DIV64_SOFT: digit divisions, the edges and gradients in 32-bit
 * words) and requires the same hash, so those paths give the host's pixels
 * for all these frames, not only for the firmware's scenario (the -Os
 * copies and the Cortex-M band clear are the firmware's, checked by its
 * frame CRCs; test-armhf compares the hash of its 32-bit ARM build). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "test_render_common.h"
#include "support/testutil.h"

#define MAXV 9
#define MAXT 6

static uint32_t seed;
static uint32_t rnd(void)
{
    seed = seed * 1664525u + 1013904223u;
    return seed >> 8;
}
static double urand(void) { return (rnd() & 0xFFFFFF) / 16777216.0; }

/* Texels that say they are texels: G = 255 - R, B = 0x5A (RGB888). */
static int is_texel(const uint8_t *p) { return p[1] == 255 - p[0] && p[2] == 0x5A; }

/* FNV-1a over the frames' pixels (each row's pixels, not the stride's padding). */
static uint64_t frame_hash = UINT64_C(14695981039346656037);
static void hash_rows(const uint8_t *pix, size_t stride, size_t row_bytes, unsigned rows)
{
    unsigned row;
    size_t i;
    for (row = 0; row < rows; row++)
        for (i = 0; i < row_bytes; i++)
            frame_hash = (frame_hash ^ pix[row * stride + i]) * UINT64_C(1099511628211);
}

/* Rows of RGB888 pixels hold only texels and the clear colour (0). */
static void only_texels(const uint8_t *pix, size_t stride, int w, unsigned rows)
{
    unsigned row;
    int x;
    for (row = 0; row < rows; row++)
        for (x = 0; x < w; x++) {
            const uint8_t *q = pix + row * stride + 3u * (size_t)x;
            assert_true((q[0] | q[1] | q[2]) == 0 || is_texel(q));
        }
}

/* The display: checks a band (when the frame's mode allows) and hands the
 * buffer back at once. */
typedef struct display {
    mbc_render *r;
    int w, check;
    size_t row_bytes;
    long bands;
} display;

static void on_band(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y,
                    unsigned lines)
{
    display *d = (display *)user;
    (void)y;
    if (d->check)
        only_texels((const uint8_t *)pixels, stride, d->w, lines);
    hash_rows((const uint8_t *)pixels, stride, d->row_bytes, lines);
    d->bands++;
    mbc_render_band_done(d->r, buf);
}

/* One random frame; returns the triangles kept. */
static unsigned one_frame(const uint16_t *tex565, const uint8_t *tex888)
{
    const int w = 1 + (int)(rnd() % 330), h = 1 + (int)(rnd() % 250), band = 1 + (int)(rnd() % h);
    const int out888 = rnd() & 1, nv = 3 + (int)(rnd() % (MAXV - 2)), nt = 1 + (int)(rnd() % MAXT);
    const double near = 0.01 + urand() * 10, far = near * (1.0001 + urand() * 254.99), fovy = 1 + urand() * 178;
    const int tw = 1 << (rnd() % 11), th = 1 << (rnd() % 11);
    const size_t stride = (size_t)w * (out888 ? 3u : 2u) + (rnd() % 3) * 2u;
    mbc_render_config cfg;
    mbc_render_camera cam;
    mbc_render_params p;
    mbc_render_mesh m;
    mbc_render_stats st;
    mbc_texture tex;
    mbc_render *r;
    int32_t pos[3 * MAXV];
    uint16_t uv[2 * MAXV], tris[3 * MAXT];
    uint8_t flags[MAXT], inten[MAXV], *buf[2];
    int16_t nrm[3 * MAXV];
    int k, rc, check, guard = 0;
    display d;
    size_t size;
    void *mem;

    memset(&cfg, 0, sizeof(cfg));
    memset(&cfg, 0, sizeof cfg);
    cfg.width = (uint16_t)w;
    cfg.height = (uint16_t)h;
    cfg.band_lines = (uint16_t)band;
    cfg.max_vertices = MAXV;
    cfg.max_triangles = MAXT;
    cfg.format = out888 ? MBC_PIX_RGB888 : MBC_PIX_RGB565;
    size = mbc_render_size(cfg.width, cfg.band_lines, MAXV, MAXT);
    assert_true(size > 0);
    mem = malloc(size);
    assert_int_equal(mbc_render_init(&r, mem, size, &cfg), MBC_OK);
    if (mbc_render_camera_fovy(&cam, (mbc_q16_t)(near * 65536), (mbc_q16_t)(far * 65536),
                               mbc_deg_to_angle((mbc_q16_t)(fovy * 65536)), w, h) != MBC_OK ||
        mbc_render_set_camera(r, &cam) != MBC_OK) {
        free(mem);
        return 0;                              /* refused: fine, nothing to draw */
    }
    buf[0] = malloc(stride * (size_t)h);
    buf[1] = malloc(stride * (size_t)h);
    d.r = r;
    d.w = w;
    d.check = 0;
    d.row_bytes = (size_t)w * (out888 ? 3u : 2u);
    d.bands = 0;
    if (band == h)
        assert_int_equal(mbc_render_set_output(r, buf[0], NULL, stride, 1, NULL, NULL), MBC_OK);
    else
        assert_int_equal(mbc_render_set_output(r, buf[0], buf[1], stride, 0, on_band, &d), MBC_OK);
    for (k = 0; k < 3 * nv; k++) {
        const int mode = (int)(rnd() % 4);
        double v = mode == 0 ? (urand() * 2 - 1) * far : mode == 1 ? (urand() * 2 - 1) * far * 0.01
                 : mode == 2 ? (urand() * 2 - 1) * near * 0.5 : (urand() * 2 - 1) * 200;
        if (k % 3 == 2 && (mode == 1 || mode == 2))
            v = fabs(v) + near * (mode == 2 ? 1.0 + urand() * 0.01 : 0.5);
        pos[k] = (int32_t)(v * 65536);
    }
    for (k = 0; k < 2 * nv; k++)
        uv[k] = (uint16_t)rnd();
    for (k = 0; k < 3 * nt; k++)
        tris[k] = (uint16_t)(rnd() % (unsigned)nv);
    for (k = 0; k < nt; k++)
        flags[k] = (uint8_t)(rnd() & 0x1F);
    for (k = 0; k < nv; k++)
        inten[k] = (uint8_t)rnd();
    for (k = 0; k < 3 * nv; k++)
        nrm[k] = (int16_t)((int)(rnd() % 32769) - 16384);
    if (rnd() & 1)
        assert_int_equal(mbc_texture_init(&tex, tex565, (unsigned)tw, (unsigned)th, MBC_PIX_RGB565), MBC_OK);
    else
        assert_int_equal(mbc_texture_init(&tex, tex888, (unsigned)tw, (unsigned)th, MBC_PIX_RGB888), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.texture = (rnd() % 5) ? &tex : NULL;
    p.flags = (rnd() & 1 ? MBC_RENDER_BILINEAR : 0u) | (rnd() & 1 ? MBC_RENDER_LIGHT : 0u) |
              (rnd() % 4 == 0 ? MBC_RENDER_NO_CULL : 0u) | (rnd() % 8 == 0 ? MBC_RENDER_NO_DEPTH : 0u);
    m = tr_textured_mesh(nv, nt, pos, uv, tris, (rnd() & 1) ? flags : NULL);
    m.intensity = (rnd() & 1) ? inten : NULL;
    m.normal_q14 = (rnd() & 1) ? nrm : NULL;
    /* only texels and the clear colour (0): RGB888 texels to RGB888, unlit, nearest */
    check = out888 && p.texture && tex.format == MBC_PIX_RGB888 &&
            !(p.flags & (MBC_RENDER_BILINEAR | MBC_RENDER_LIGHT));
    d.check = check;
    assert_int_equal(mbc_render_begin(r, &p), MBC_OK);
    rc = mbc_render_add_mesh(r, &m);
    assert_true(rc == MBC_OK || rc == MBC_ELIMIT);
    if (band == h) {
        assert_int_equal(mbc_render_frame(r), MBC_OK);
    } else {
        /* a band a call, each handed back at once: never busy, bounded */
        while ((rc = mbc_render_band(r)) != MBC_RENDER_DONE) {
            assert_int_equal(rc, MBC_OK);
            assert_true(++guard <= (h + band - 1) / band);
        }
        assert_int_equal(d.bands, (h + band - 1) / band);
    }
    if (band == h && check)
        only_texels(buf[0], stride, w, (unsigned)h);
    if (band == h)
        hash_rows(buf[0], stride, d.row_bytes, (unsigned)h);
    mbc_render_get_stats(r, &st);
    assert_true(st.kept <= (unsigned)nt + MBC_RENDER_CLIP_POOL);
    free(buf[0]);
    free(buf[1]);
    free(mem);
    return st.kept;
}

static void test_random_frames(void **state)
{
    const long n = tu_under_valgrind() ? 1000 : 20000;
    static uint16_t tex565[1024 * 1024];
    static uint8_t tex888[1024 * 1024 * 3];
    long i, kept = 0;
    (void)state;
    seed = 20261213u;
    for (i = 0; i < 1024 * 1024; i++) {
        tex565[i] = (uint16_t)rnd();
        tex888[3 * i] = (uint8_t)rnd();
        tex888[3 * i + 1] = (uint8_t)(255 - tex888[3 * i]);
        tex888[3 * i + 2] = 0x5A;
    }
    for (i = 0; i < n; i++)
        kept += one_frame(tex565, tex888);
    print_message("%ld random frames, %ld triangles kept\n", n, kept);
    print_message("frame hash %016llx\n", (unsigned long long)frame_hash);
    assert_true(kept > n / 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
