/* Rendering engine API (include/mbc/render.h): memory and argument checks,
 * frame states, band rendering (every band height gives the same pixels;
 * double-buffered bands with a DMA-style acknowledgement), depth test,
 * culling, lighting, clear colour and strides, and golden frames.
 *
 * Golden frames live in tests/golden/render/ (PPM). On a mismatch the test
 * writes NAME.actual.ppm and NAME.diff.ppm into build/test-render-golden/.
 * Regenerate them on purpose with
 *   MBC_REGEN_GOLDEN=1 build/tests/test_render     (or: make render-golden-regen)
 * run from the repository root (or with MBC_ROOT set). */
#define _POSIX_C_SOURCE 200809L /* mkdir */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <sys/stat.h>
#include <sys/types.h>

#include "test_render_common.h"
#include "support/testutil.h"

#define QW 176
#define QH 144

/* ---- A test scene: a textured, lit head-like ellipsoid and a second
 *      untextured ellipsoid crossing it ---------------------------------------- */
typedef struct scene {
    tr_mesh head, ball;
    int32_t *head_eye, *ball_eye;
    int16_t *head_n, *ball_n;
    uint16_t *uv;
    uint8_t *flags;
    uint16_t tex565[256 * 128];
    uint8_t tex888[256 * 128 * 3];
} scene;

static void normals(const tr_mesh *m, const tr_pose *ps, int16_t **out)
{
    int16_t *n = malloc((size_t)m->nv * 3 * sizeof(int16_t));
    int i, k;
    for (i = 0; i < m->nv; i++) {
        double d[3], e[3], len;
        /* an ellipsoid's normal is close to its radial direction: good enough */
        for (k = 0; k < 3; k++)
            d[k] = m->p[3 * i + k];
        for (k = 0; k < 3; k++)
            e[k] = ps->m[k][0] * d[0] + ps->m[k][1] * d[1] + ps->m[k][2] * d[2];
        len = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        for (k = 0; k < 3; k++)
            n[3 * i + k] = (int16_t)floor(e[k] / len * 16384 + 0.5);
    }
    *out = n;
}

static void scene_make(scene *s, double yaw)
{
    tr_pose ph = tr_pose_make(yaw, 8, 4, 0.1, 0.0, 6.2), pb = tr_pose_make(0, 0, 0, 0.75, -0.4, 5.6);
    mbc_q16_t *rest, centre[3] = {0, 0, 0};
    int i, x, y;

    memset(s, 0, sizeof(*s));
    s->head = tr_uv_sphere(16, 24, 0.78, 1.0, 0.88);
    s->ball = tr_uv_sphere(8, 12, 0.35, 0.35, 0.35);
    s->head_eye = tr_eye_q16(&s->head, &ph);
    s->ball_eye = tr_eye_q16(&s->ball, &pb);
    normals(&s->head, &ph, &s->head_n);
    normals(&s->ball, &pb, &s->ball_n);
    rest = malloc((size_t)s->head.nv * 3 * sizeof(mbc_q16_t));
    for (i = 0; i < 3 * s->head.nv; i++)
        rest[i] = tr_q16(s->head.p[i]);
    s->uv = malloc((size_t)s->head.nv * 2 * sizeof(uint16_t));
    s->flags = malloc((size_t)s->head.nt);
    assert_int_equal(mbc_sphere_uv(rest, (uint32_t)s->head.nv, centre, s->head.tris,
                                   (uint32_t)s->head.nt, s->uv, s->flags), MBC_OK);
    free(rest);
    /* checker with grid lines, a colour ramp in u and a marker column */
    for (y = 0; y < 128; y++)
        for (x = 0; x < 256; x++) {
            uint8_t *p = s->tex888 + 3 * (y * 256 + x);
            int chk = ((x >> 4) + (y >> 4)) & 1;
            p[0] = (uint8_t)((chk ? 225 : 190) * (192 + x / 4) / 256);
            p[1] = (uint8_t)(chk ? 180 : 145);
            p[2] = (uint8_t)((chk ? 150 : 120) * (256 - x / 4) / 256);
            if (x % 16 == 0 || y % 16 == 0) { p[0] = 60; p[1] = 60; p[2] = 80; }
            if (abs(x - 128) <= 1 && y < 50) { p[0] = 30; p[1] = 160; p[2] = 60; }
            s->tex565[y * 256 + x] = r_888_to_565(p[0], p[1], p[2]);
        }
}

static void scene_free(scene *s)
{
    tr_mesh_free(&s->head);
    tr_mesh_free(&s->ball);
    free(s->head_eye);
    free(s->ball_eye);
    free(s->head_n);
    free(s->ball_n);
    free(s->uv);
    free(s->flags);
}

/* S_ANY_SIZE: the row filler for any texture size (raster_span.c), not the
 * one for the codec's 256 x 128 texture (raster_span_std.c) */
enum { S_BILINEAR = 1, S_LIGHT = 2, S_TEX888 = 4, S_UNTEXTURED = 8, S_ANY_SIZE = 16 };

/* Draw the scene into c (begin, both meshes, all bands). */
static void scene_draw(tr_ctx *c, scene *s, unsigned mode)
{
    mbc_render_camera cam = tr_camera(c->w, c->h, 4.0, 9.0, 30.0);
    mbc_texture tex;
    mbc_render_params p;
    mbc_render_mesh m;

    assert_int_equal(mbc_render_set_camera(c->r, &cam), MBC_OK);
    if (mode & S_TEX888)
        assert_int_equal(mbc_texture_init(&tex, s->tex888, 256, 128, MBC_PIX_RGB888), MBC_OK);
    else
        assert_int_equal(mbc_texture_init(&tex, s->tex565, 256, 128, MBC_PIX_RGB565), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.texture = (mode & S_UNTEXTURED) ? NULL : &tex;
    p.flags = ((mode & S_BILINEAR) ? MBC_RENDER_BILINEAR : 0u) | ((mode & S_LIGHT) ? MBC_RENDER_LIGHT : 0u);
    p.clear_rgb[0] = 10;
    p.clear_rgb[1] = 20;
    p.clear_rgb[2] = 40;
    p.colour_rgb[0] = 240;
    p.colour_rgb[1] = 200;
    p.colour_rgb[2] = 120;
    p.light_dir_q14[0] = -5000;
    p.light_dir_q14[1] = 6000;
    p.light_dir_q14[2] = -14000;
    p.ambient = 60;
    p.diffuse = 200;
    assert_int_equal(mbc_render_begin(c->r, &p), MBC_OK);
    if (mode & S_ANY_SIZE)
        r_pick_rows(c->r, 0);
    memset(&m, 0, sizeof(m));
    m.vertex_count = (uint32_t)s->head.nv;
    m.triangle_count = (uint32_t)s->head.nt;
    m.pos_q16 = s->head_eye;
    m.normal_q14 = s->head_n;
    m.uv = s->uv;
    m.tris = s->head.tris;
    m.tri_flags = s->flags;
    assert_int_equal(mbc_render_add_mesh(c->r, &m), MBC_OK);
    m.vertex_count = (uint32_t)s->ball.nv;
    m.triangle_count = (uint32_t)s->ball.nt;
    m.pos_q16 = s->ball_eye;
    m.normal_q14 = s->ball_n;
    m.tris = s->ball.tris;
    m.tri_flags = NULL; /* the ball samples whatever uv: 0 */
    {
        /* (the uv, like the triangles, stay the renderer's until the frame is done) */
        uint16_t *zero = calloc((size_t)s->ball.nv * 2, sizeof(uint16_t));
        m.uv = zero;
        assert_int_equal(mbc_render_add_mesh(c->r, &m), MBC_OK);
        assert_int_equal(mbc_render_frame(c->r), MBC_OK);
        free(zero);
    }
}

/* ---- Arguments, memory, states --------------------------------------------------- */
static void test_size_and_init(void **state)
{
    mbc_render_config cfg;
    mbc_render *r;
    size_t size;
    void *mem;
    (void)state;

    assert_int_equal(mbc_render_size(0, 16, 100, 100), 0);
    assert_int_equal(mbc_render_size(176, 0, 100, 100), 0);
    assert_int_equal(mbc_render_size(5000, 16, 100, 100), 0);
    assert_int_equal(mbc_render_size(176, 16, 70000, 100), 0);
    size = mbc_render_size(176, 16, 496, 600);
    assert_true(size > 0);
    /* grows with each parameter by the documented amounts */
    assert_true(mbc_render_size(176, 17, 496, 600) >= size + 176 * 2);
    assert_true(mbc_render_size(176, 16, 497, 600) >= size + 16);
    assert_true(mbc_render_size(176, 16, 496, 601) >= size + 12);
    memset(&cfg, 0, sizeof(cfg));
    memset(&cfg, 0, sizeof cfg);
    cfg.width = 176;
    cfg.height = 144;
    cfg.band_lines = 16;
    cfg.max_vertices = 496;
    cfg.max_triangles = 600;
    cfg.format = MBC_PIX_RGB565;
    mem = malloc(size + 8);
    assert_int_equal(mbc_render_init(NULL, mem, size, &cfg), MBC_EINVAL);
    assert_int_equal(mbc_render_init(&r, NULL, size, &cfg), MBC_EINVAL);
    assert_null(r);
    assert_int_equal(mbc_render_init(&r, mem, size - 1, &cfg), MBC_ESMALL);
    assert_int_equal(mbc_render_init(&r, (uint8_t *)mem + 4, size, &cfg), MBC_EALIGN);
    cfg.band_lines = 145;
    assert_int_equal(mbc_render_init(&r, mem, size, &cfg), MBC_EINVAL);
    cfg.band_lines = 16;
    cfg.format = 7;
    assert_int_equal(mbc_render_init(&r, mem, size, &cfg), MBC_EINVAL);
    cfg.format = MBC_PIX_RGB565;
    assert_int_equal(mbc_render_init(&r, mem, size, &cfg), MBC_OK);
    assert_ptr_equal(r, mem);
    free(mem);
}

static void test_camera(void **state)
{
    mbc_render_camera cam;
    tr_ctx c;
    double t = 4.0 * tan(15.0 * TR_PI / 180.0);
    (void)state;

    assert_int_equal(mbc_render_camera_fovy(&cam, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), 176,
                                            144), MBC_OK);
    assert_true(fabs(cam.hy_q16 / 65536.0 - t) < 1e-4);
    assert_true(fabs(cam.hx_q16 / 65536.0 - t * 176 / 144) < 1e-4);
    assert_int_equal(mbc_render_camera_fovy(&cam, MBC_Q16(4), MBC_Q16(9), 0, 176, 144), MBC_EINVAL);
    assert_int_equal(mbc_render_camera_fovy(NULL, MBC_Q16(4), MBC_Q16(9), 100, 176, 144), MBC_EINVAL);
    assert_int_equal(tr_open(&c, 32, 32, 32, MBC_PIX_RGB565, 8, 8), MBC_OK);
    cam = tr_camera(32, 32, 4, 9, 30);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    cam.far_q16 = cam.near_q16;           /* F <= D */
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_EINVAL);
    cam = tr_camera(32, 32, 0.01, 9, 30); /* F > 256 D */
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_EINVAL);
    cam = tr_camera(32, 32, 4, 9, 30);
    cam.hx_q16 = 0;
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_EINVAL);
    tr_close(&c);
}

static void test_states_and_errors(void **state)
{
    tr_ctx c;
    mbc_render_params p;
    mbc_render_mesh m;
    mbc_render_stats st;
    mbc_texture tex;
    static uint16_t tx[16];
    int32_t pos[9] = {0, 0, MBC_Q16(5), MBC_Q16(1), 0, MBC_Q16(5), 0, MBC_Q16(1), MBC_Q16(5)};
    uint16_t tris[6] = {0, 1, 2, 0, 3, 1};
    (void)state;

    assert_int_equal(tr_open(&c, 32, 24, 8, MBC_PIX_RGB565, 3, 1), MBC_OK);
    memset(&p, 0, sizeof(p));
    memset(&m, 0, sizeof(m));
    m.vertex_count = 3;
    m.triangle_count = 1;
    m.pos_q16 = pos;
    m.tris = tris;
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_ESTATE);   /* no frame */
    assert_int_equal(mbc_render_band(c.r), MBC_ESTATE);
    assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
    m.triangle_count = 2;                                          /* index 3 >= 3 */
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_EINDEX);
    mbc_render_get_stats(c.r, &st);
    assert_int_equal(st.kept, 0);
    m.triangle_count = 1;
    m.pos_q16 = NULL;
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_EINVAL);
    m.pos_q16 = pos;
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_ELIMIT);   /* vertex slots */
    assert_int_equal(mbc_render_band(c.r), MBC_OK);
    assert_int_equal(mbc_render_begin(c.r, &p), MBC_ESTATE);       /* bands running */
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_ESTATE);
    assert_int_equal(mbc_render_band(c.r), MBC_OK);
    assert_int_equal(mbc_render_band(c.r), MBC_OK);
    assert_int_equal(mbc_render_band(c.r), MBC_RENDER_DONE);
    mbc_render_get_stats(c.r, &st);
    assert_int_equal(st.bands, 3);
    assert_int_equal(st.kept, 1);
    /* textures */
    assert_int_equal(mbc_texture_init(&tex, tx, 3, 4, MBC_PIX_RGB565), MBC_EINVAL);
    assert_int_equal(mbc_texture_init(&tex, tx, 4, 2048, MBC_PIX_RGB565), MBC_EINVAL);
    assert_int_equal(mbc_texture_init(&tex, (uint8_t *)tx + 1, 4, 4, MBC_PIX_RGB565), MBC_EALIGN);
    assert_int_equal(mbc_texture_init(&tex, tx, 4, 4, 3), MBC_EINVAL);
    assert_int_equal(mbc_texture_init(&tex, tx, 4, 4, MBC_PIX_RGB565), MBC_OK);
    p.texture = &tex;
    assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_EINVAL); /* textured without uv */
    /* outputs */
    assert_int_equal(mbc_render_set_output(c.r, c.bands[0], NULL, 63, 0, NULL, NULL), MBC_EINVAL);
    assert_int_equal(mbc_render_set_output(c.r, c.bands[0] + 1, NULL, 64, 0, NULL, NULL), MBC_EALIGN);
    assert_int_equal(mbc_render_set_output(c.r, c.frame, c.bands[1], 64, 1, NULL, NULL), MBC_EINVAL);
    /* triangle capacity */
    tr_close(&c);
    assert_int_equal(tr_open(&c, 32, 24, 24, MBC_PIX_RGB565, 8, 1), MBC_OK);
    p.texture = NULL;
    m.vertex_count = 4;
    m.triangle_count = 2;
    {
        int32_t pos4[12] = {0, 0, MBC_Q16(5), MBC_Q16(1), 0, MBC_Q16(5), 0, MBC_Q16(1), MBC_Q16(5),
                            MBC_Q16(1), -MBC_Q16(1), MBC_Q16(5)};
        m.pos_q16 = pos4;
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_ELIMIT);
        mbc_render_get_stats(c.r, &st);
        assert_int_equal(st.kept, 1);
        assert_int_equal(st.dropped, 1);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
    }
    tr_close(&c);
}

/* ---- Bands --------------------------------------------------------------------------- */
static void test_bands_equal_whole_frame(void **state)
{
    static const int bands[] = {1, 7, 16, QH};
    static const unsigned modes[] = {0, S_BILINEAR, S_LIGHT | S_TEX888, S_BILINEAR | S_LIGHT,
                                     S_UNTEXTURED};
    scene s;
    int f, b;
    size_t mi;
    (void)state;

    scene_make(&s, -25);
    for (f = 0; f < 2; f++)
        for (mi = 0; mi < sizeof(modes) / sizeof(modes[0]); mi++) {
            tr_ctx whole;
            size_t bytes = (size_t)QW * QH * (f == MBC_PIX_RGB565 ? 2 : 3);
            assert_int_equal(tr_open(&whole, QW, QH, QH, f, 1000, 2000), MBC_OK);
            scene_draw(&whole, &s, modes[mi]);
            for (b = 0; b < 4; b++) {
                tr_ctx c;
                assert_int_equal(tr_open(&c, QW, QH, bands[b], f, 1000, 2000), MBC_OK);
                scene_draw(&c, &s, modes[mi]);
                assert_memory_equal(c.frame, whole.frame, bytes);
                tr_close(&c);
            }
            tr_close(&whole);
        }
    scene_free(&s);
}

/* The row fillers specialised for the codec's texture size (constant
 * shifts) draw exactly what those for any size do, in every textured mode
 * and both output formats. */
static void test_codec_texture_rows(void **state)
{
    scene s;
    unsigned mode;
    int f;
    (void)state;
    scene_make(&s, -25);
    for (f = 0; f < 2; f++)
        for (mode = 0; mode < 8; mode++) {
            tr_ctx a, b;
            assert_int_equal(tr_open(&a, QW, QH, 16, f, 1000, 2000), MBC_OK);
            assert_int_equal(tr_open(&b, QW, QH, 16, f, 1000, 2000), MBC_OK);
            scene_draw(&a, &s, mode);
            scene_draw(&b, &s, mode | S_ANY_SIZE);
            assert_true(a.r->rows != b.r->rows);
            assert_memory_equal(a.frame, b.frame, (size_t)QW * QH * (f == MBC_PIX_RGB565 ? 2 : 3));
            tr_close(&a);
            tr_close(&b);
        }
    scene_free(&s);
}

/* The set-up cache: a triangle that continues into the next band is not
 * set up again while the cache has room (the pixels are the same, above),
 * so bands of 16 lines cost hardly more set-ups than the whole frame. */
static void test_setup_cache(void **state)
{
    scene s;
    tr_ctx whole, c;
    mbc_render_stats sw, sb;
    (void)state;
    scene_make(&s, -25);
    assert_int_equal(tr_open(&whole, QW, QH, QH, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    scene_draw(&whole, &s, S_LIGHT);
    mbc_render_get_stats(whole.r, &sw);
    assert_int_equal(tr_open(&c, QW, QH, 16, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    scene_draw(&c, &s, S_LIGHT);
    mbc_render_get_stats(c.r, &sb);
    printf("# set-ups: whole frame %u, 16-line bands %u (%u kept triangles, cache %d)\n",
           (unsigned)sw.setups, (unsigned)sb.setups, (unsigned)sb.kept, MBC_RENDER_SETUP_CACHE);
    assert_true(sw.setups > 0 && sw.setups <= sw.kept);
    assert_true(sb.setups >= sw.setups);
    if (MBC_RENDER_SETUP_CACHE >= 32)
        assert_true(sb.setups <= sw.setups + sw.setups / 50);
    tr_close(&c);
    tr_close(&whole);
    scene_free(&s);
}

/* The band memory (mbc_render_band_memory: the band's z-buffer and the
 * set-up cache) holds nothing outside the bands: meshes whose positions
 * lie there are drawn as from anywhere else, frame after frame (the
 * decoder keeps the deformed mesh there). band_min = 1: a band memory
 * made as big as the positions (band_memory_min), which the default one
 * of band_lines lines is not. */
static void check_band_memory(int band_lines, int band_min)
{
    scene s;
    tr_ctx ref, c;
    size_t bytes, need, bytes_head, i, size0;
    uint8_t *mem, *vmem;
    int32_t *head_eye, *ball_eye;
    int k;
    scene_make(&s, -25);
    bytes_head = (size_t)s.head.nv * 3u * sizeof(int32_t);
    need = bytes_head + (size_t)s.ball.nv * 3u * sizeof(int32_t);
    assert_int_equal(tr_open(&ref, QW, QH, 16, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    scene_draw(&ref, &s, S_LIGHT);
    assert_int_equal(tr_open_min(&c, QW, QH, band_lines, MBC_PIX_RGB565, 1000, 2000,
                                 band_min ? (uint32_t)need : 0u), MBC_OK);
    assert_null(mbc_render_band_memory(c.r, NULL));
    mem = mbc_render_band_memory(c.r, &bytes);
    vmem = mbc_render_vertex_memory(c.r, &i);
    assert_true(((uintptr_t)mem & 7u) == 0);
    assert_true(vmem >= mem + bytes);                 /* the vertex cache after it */
    size0 = mbc_render_size(QW, (unsigned)band_lines, 1000, 2000);
    if (band_min) {
        assert_true(mbc_render_band_memory_size(QW, (unsigned)band_lines) < need);
        assert_true(bytes >= need && bytes < need + 8u);
        assert_int_equal(mbc_render_size_config(&(mbc_render_config){ QW, QH, (uint16_t)band_lines,
                                                   1000, 2000, MBC_PIX_RGB565, (uint32_t)need }),
                         size0 + bytes - mbc_render_band_memory_size(QW, (unsigned)band_lines));
    } else {
        assert_int_equal(bytes, mbc_render_band_memory_size(QW, (unsigned)band_lines));
        assert_true(need <= bytes);
    }
    head_eye = s.head_eye;
    ball_eye = s.ball_eye;
    for (k = 0; k < 3; k++) {
        /* whatever the last frame's bands left, then the positions */
        for (i = 0; i < bytes; i++)
            mem[i] = (uint8_t)(0x5A + k + i);
        memcpy(mem, head_eye, bytes_head);
        memcpy(mem + bytes_head, ball_eye, need - bytes_head);
        s.head_eye = (int32_t *)(void *)mem;
        s.ball_eye = (int32_t *)(void *)(mem + bytes_head);
        memset(c.frame, 0, (size_t)QW * QH * 2u);
        scene_draw(&c, &s, S_LIGHT);
        assert_memory_equal(c.frame, ref.frame, (size_t)QW * QH * 2u);
    }
    s.head_eye = head_eye;
    s.ball_eye = ball_eye;
    tr_close(&c);
    tr_close(&ref);
    scene_free(&s);
}

static void test_band_memory(void **state)
{
    mbc_render_config cfg;
    (void)state;
    assert_int_equal(mbc_render_band_memory_size(QW, 16),
                     ((2u * QW * 16u + 7u) & ~(size_t)7u) +
                         (((size_t)MBC_RENDER_SETUP_CACHE * sizeof(r_cont) + 7u) & ~(size_t)7u));
    assert_int_equal(mbc_render_band_memory_size(0, 16), 0);
    assert_int_equal(mbc_render_band_memory_size(QW, 0), 0);
    assert_null(mbc_render_band_memory(NULL, NULL));
    /* a minimum beyond MBC_RENDER_BAND_MEMORY_MAX (an uninitialised field, say) is refused */
    memset(&cfg, 0, sizeof cfg);
    cfg.width = QW;
    cfg.height = QH;
    cfg.band_lines = 16;
    cfg.max_vertices = 10;
    cfg.max_triangles = 10;
    assert_int_equal(mbc_render_size_config(&cfg), mbc_render_size(QW, 16, 10, 10));
    cfg.band_memory_min = MBC_RENDER_BAND_MEMORY_MAX + 1u;
    assert_int_equal(mbc_render_size_config(&cfg), 0);
    assert_int_equal(mbc_render_size_config(NULL), 0);
    {
        static uint64_t mem[1024];
        mbc_render *r;
        assert_int_equal(mbc_render_init(&r, mem, sizeof mem, &cfg), MBC_EINVAL);
    }
    check_band_memory(16, 0);
    check_band_memory(2, 1);
}

/* A frame taller than 256 rows: the sort buckets hold several rows, so a
 * triangle may be activated a band before its first row; bands of any
 * height (with the set-up cache in play) still give the whole frame's
 * pixels. */
static void test_tall_frame_bands(void **state)
{
    static const int bands[] = {1, 3, 16, 64};
    enum { TW = 240, TH = 600 };
    scene s;
    tr_ctx whole;
    int b;
    (void)state;
    scene_make(&s, 10);
    assert_int_equal(tr_open(&whole, TW, TH, TH, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    scene_draw(&whole, &s, S_LIGHT | S_BILINEAR);
    for (b = 0; b < 4; b++) {
        tr_ctx c;
        mbc_render_stats st;
        assert_int_equal(tr_open(&c, TW, TH, bands[b], MBC_PIX_RGB565, 1000, 2000), MBC_OK);
        scene_draw(&c, &s, S_LIGHT | S_BILINEAR);
        mbc_render_get_stats(c.r, &st);
        printf("# %d x %d in %d-line bands: %u set-ups for %u kept triangles\n", TW, TH, bands[b],
               (unsigned)st.setups, (unsigned)st.kept);
        assert_memory_equal(c.frame, whole.frame, (size_t)TW * TH * 2);
        tr_close(&c);
    }
    tr_close(&whole);
    scene_free(&s);
}

/* A display that acknowledges transfers later (DMA): band k+1 renders while
 * band k is outstanding; a third band must wait. */
typedef struct dma {
    tr_ctx *c;
    int pending[2];
    unsigned y[2], lines[2];
    const void *pix[2];
    int busy_seen;
} dma;

static void dma_band(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y,
                     unsigned lines)
{
    dma *d = user;
    (void)stride;
    assert_false(d->pending[buf]);
    d->pending[buf] = 1;
    d->pix[buf] = pixels;
    d->y[buf] = y;
    d->lines[buf] = lines;
}

static void dma_complete(dma *d, unsigned buf)
{
    unsigned k;
    for (k = 0; k < d->lines[buf]; k++)
        memcpy(d->c->frame + (size_t)(d->y[buf] + k) * d->c->stride,
               (const uint8_t *)d->pix[buf] + k * d->c->stride, d->c->stride);
    d->pending[buf] = 0;
    mbc_render_band_done(d->c->r, buf);
}

static void test_double_buffered_bands(void **state)
{
    scene s;
    tr_ctx whole, c;
    dma d;
    int rc, nb, single;
    mbc_render_camera cam = tr_camera(QW, QH, 4.0, 9.0, 30.0);
    (void)state;

    scene_make(&s, 20);
    assert_int_equal(tr_open(&whole, QW, QH, QH, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    scene_draw(&whole, &s, S_LIGHT);
    for (single = 0; single < 2; single++) {
        mbc_texture tex;
        mbc_render_params p;
        mbc_render_mesh m;
        uint16_t *zero;
        assert_int_equal(tr_open(&c, QW, QH, 16, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
        memset(&d, 0, sizeof(d));
        d.c = &c;
        assert_int_equal(mbc_render_set_output(c.r, c.bands[0], single ? NULL : c.bands[1],
                                               c.stride, 0, dma_band, &d), MBC_OK);
        /* the same frame as scene_draw, by hand, bands one by one */
        assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
        assert_int_equal(mbc_texture_init(&tex, s.tex565, 256, 128, MBC_PIX_RGB565), MBC_OK);
        memset(&p, 0, sizeof(p));
        p.texture = &tex;
        p.flags = MBC_RENDER_LIGHT;
        p.clear_rgb[0] = 10; p.clear_rgb[1] = 20; p.clear_rgb[2] = 40;
        p.light_dir_q14[0] = -5000; p.light_dir_q14[1] = 6000; p.light_dir_q14[2] = -14000;
        p.ambient = 60;
        p.diffuse = 200;
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        memset(&m, 0, sizeof(m));
        m.vertex_count = (uint32_t)s.head.nv;
        m.triangle_count = (uint32_t)s.head.nt;
        m.pos_q16 = s.head_eye;
        m.normal_q14 = s.head_n;
        m.uv = s.uv;
        m.tris = s.head.tris;
        m.tri_flags = s.flags;
        assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
        zero = calloc((size_t)s.ball.nv * 2, sizeof(uint16_t)); /* kept until the last band */
        {
            m.vertex_count = (uint32_t)s.ball.nv;
            m.triangle_count = (uint32_t)s.ball.nt;
            m.pos_q16 = s.ball_eye;
            m.normal_q14 = s.ball_n;
            m.uv = zero;
            m.tris = s.ball.tris;
            m.tri_flags = NULL;
            assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
        }
        nb = 0;
        while ((rc = mbc_render_band(c.r)) != MBC_RENDER_DONE) {
            if (rc == MBC_RENDER_BUSY) {
                /* both (or the only) buffers are with the display: finish the oldest */
                unsigned k = single ? 0 : (unsigned)(nb % 2);
                d.busy_seen++;
                assert_true(d.pending[k]);
                dma_complete(&d, k);
                continue;
            }
            assert_int_equal(rc, MBC_OK);
            nb++;
        }
        /* mbc_render_frame refuses to wait on an asynchronous display */
        if (d.pending[0]) dma_complete(&d, 0);
        if (d.pending[1]) dma_complete(&d, 1);
        free(zero);
        assert_int_equal(nb, 9);
        assert_true(d.busy_seen >= 7);
        assert_memory_equal(c.frame, whole.frame, (size_t)QW * QH * 2);
        tr_close(&c);
    }
    /* frame mode: bands of 16 lines drawn straight into a full frame buffer */
    assert_int_equal(tr_open(&c, QW, QH, 16, MBC_PIX_RGB565, 1000, 2000), MBC_OK);
    assert_int_equal(mbc_render_set_output(c.r, c.frame, NULL, c.stride, 1, NULL, NULL), MBC_OK);
    scene_draw(&c, &s, S_LIGHT);
    assert_memory_equal(c.frame, whole.frame, (size_t)QW * QH * 2);
    tr_close(&c);
    tr_close(&whole);
    scene_free(&s);
}

/* ---- Depth, culling, lighting, clearing ------------------------------------------------ */
static void quad_mesh(int32_t *pos, double x0, double y0, double x1, double y1, double z)
{
    pos[0] = tr_q16(x0); pos[1] = tr_q16(y0); pos[2] = tr_q16(z);
    pos[3] = tr_q16(x1); pos[4] = tr_q16(y0); pos[5] = tr_q16(z);
    pos[6] = tr_q16(x1); pos[7] = tr_q16(y1); pos[8] = tr_q16(z);
    pos[9] = tr_q16(x0); pos[10] = tr_q16(y1); pos[11] = tr_q16(z);
}

/* The mesh of one quad of quad_mesh(): 4 corners, 2 triangles, nothing else. */
static mbc_render_mesh quad_desc(const int32_t *pos)
{
    static const uint16_t q[6] = {0, 1, 2, 0, 2, 3}; /* CCW as seen (x right, y up) */
    mbc_render_mesh m;
    memset(&m, 0, sizeof(m));
    m.vertex_count = 4;
    m.triangle_count = 2;
    m.pos_q16 = pos;
    m.tris = q;
    return m;
}

static void draw_quads(tr_ctx *c, const mbc_render_params *p, const int32_t *pos, int nquads,
                       const uint8_t *intensity)
{
    mbc_render_mesh m;
    int i;
    assert_int_equal(mbc_render_begin(c->r, p), MBC_OK);
    for (i = 0; i < nquads; i++) {
        m = quad_desc(pos + 12 * i);
        m.intensity = intensity ? intensity + 4 * i : NULL;
        assert_int_equal(mbc_render_add_mesh(c->r, &m), MBC_OK);
    }
    assert_int_equal(mbc_render_frame(c->r), MBC_OK);
}

static void test_depth_cull_light_clear(void **state)
{
    tr_ctx c;
    mbc_render_params p;
    mbc_render_camera cam = tr_camera(40, 30, 1.0, 100.0, 60.0);
    int32_t pos[36];
    uint8_t inten[12] = {255, 255, 255, 255, 255, 255, 255, 255, 0, 255, 255, 0};
    mbc_render_stats st;
    uint32_t v;
    int x;
    (void)state;

    assert_int_equal(tr_open(&c, 40, 30, 30, MBC_PIX_RGB888, 64, 64), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.clear_rgb[0] = 1;
    p.clear_rgb[1] = 2;
    p.clear_rgb[2] = 3;
    p.colour_rgb[0] = 200;
    p.colour_rgb[1] = 100;
    p.colour_rgb[2] = 50;
    /* far quad (z = 8) drawn first covers the left, near quad (z = 4) the
     * right; overlapping in the middle: the near one wins there */
    quad_mesh(pos, -6, -4, 2, 4, 8);
    quad_mesh(pos + 12, -1, -2, 3, 2, 4);
    draw_quads(&c, &p, pos, 2, NULL);
    assert_int_equal(tr_px(&c, 0, 15), 0x010203);            /* clear */
    assert_int_equal(tr_px(&c, 5, 15), 0xC86432);            /* far quad, full light */
    /* the near quad covers x 15..34 at rows 8..22 (z 4: 1 unit = 6.5 px);
     * the far one x 5..24: the overlap shows the near one */
    v = tr_px(&c, 20, 15);
    assert_int_equal(v, 0xC86432);
    /* now make the near quad dark: the overlap must show it, the far part not */
    inten[4] = inten[5] = inten[6] = inten[7] = 0;
    draw_quads(&c, &p, pos, 2, inten);
    assert_int_equal(tr_px(&c, 20, 15), 0x000000);           /* near quad (dark) in front */
    assert_int_equal(tr_px(&c, 8, 15), 0xC86432);            /* far quad elsewhere */
    /* equal depth: the first drawn stays (GL_LESS) */
    inten[4] = inten[5] = inten[6] = inten[7] = 255;
    quad_mesh(pos + 12, -6, -4, 2, 4, 8);
    inten[0] = inten[1] = inten[2] = inten[3] = 0;
    draw_quads(&c, &p, pos, 2, inten);
    assert_int_equal(tr_px(&c, 8, 15), 0x000000);
    /* Gouraud: intensity 0 at the left corners, 255 at the right ones */
    {
        uint8_t ramp[4] = {0, 255, 255, 0};
        uint32_t prev = 0;
        quad_mesh(pos, -3, -2, 3, 2, 3);
        draw_quads(&c, &p, pos, 1, ramp);
        for (x = 4; x < 36; x++) {
            uint32_t r8 = tr_px(&c, x, 15) >> 16;
            assert_true(r8 >= prev);
            prev = r8;
        }
        assert_true(abs((int)(tr_px(&c, 20, 15) >> 16) - 100) <= 4); /* half way: 200 / 2 */
    }
    /* back faces: the quad with clockwise corners is culled, or drawn with NO_CULL */
    quad_mesh(pos, 3, -2, -3, 2, 3);
    draw_quads(&c, &p, pos, 1, NULL);
    mbc_render_get_stats(c.r, &st);
    assert_int_equal(st.culled, 2);
    assert_int_equal(tr_px(&c, 20, 15), 0x010203);
    p.flags = MBC_RENDER_NO_CULL;
    draw_quads(&c, &p, pos, 1, NULL);
    assert_int_equal(tr_px(&c, 20, 15), 0xC86432);
    /* lighting from normals: facing the light head-on gives ambient + diffuse */
    {
        int16_t nrm[12] = {0, 0, -16384, 0, 0, -16384, 0, 0, -16384, 0, 0, -16384};
        mbc_render_mesh m;
        p.flags = 0;
        p.light_dir_q14[2] = -16384;
        p.ambient = 27;
        p.diffuse = 100;
        quad_mesh(pos, -3, -2, 3, 2, 3);
        m = quad_desc(pos);
        m.normal_q14 = nrm;
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        /* intensity 127: colour * 128 / 256 */
        assert_int_equal(tr_px(&c, 20, 15), ((200u * 128 >> 8) << 16) | ((100u * 128 >> 8) << 8) | (50u * 128 >> 8));
        /* a vertex shade scales the light: 51 of 255 turns 127 into 25 */
        {
            static const uint8_t shade[4] = {51, 51, 51, 51};
            m.shade = shade;
            assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
            assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
            assert_int_equal(mbc_render_frame(c.r), MBC_OK);
            assert_int_equal(tr_px(&c, 20, 15), ((200u * 26 >> 8) << 16) | ((100u * 26 >> 8) << 8) | (50u * 26 >> 8));
        }
    }
    tr_close(&c);
}

/* Lit RGB565 texels into RGB565 output are modulated in RGB565 itself
 * (raster_pixels.h, modulate565): every channel round(c (I + 1) / 256), which
 * is within 0.71 of a level of OpenGL's c I / 255 (0.6 for the 5-bit
 * channels), for every intensity and channel extremes. */
static void test_lit_565_modulation(void **state)
{
    static const uint16_t colours[] = {0xFFFF, 0xF800, 0x07E0, 0x001F, 0x8410, 0x1234, 0x0821, 0x7BEF};
    static const uint16_t uv[8] = {16384, 16384, 49152, 16384, 49152, 49152, 16384, 49152};
    mbc_render_camera cam = tr_camera(40, 30, 1.0, 100.0, 60.0);
    tr_ctx c;
    mbc_render_params p;
    mbc_render_mesh m;
    mbc_texture tex;
    int32_t pos[12];
    uint16_t texels[4];
    uint8_t inten[4];
    unsigned k, i, ch;
    (void)state;

    assert_int_equal(tr_open(&c, 40, 30, 30, MBC_PIX_RGB565, 8, 8), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    quad_mesh(pos, -3, -2, 3, 2, 3);
    m = quad_desc(pos);
    m.uv = uv;
    m.intensity = inten;
    memset(&p, 0, sizeof(p));
    p.flags = MBC_RENDER_LIGHT;
    p.texture = &tex;
    for (k = 0; k < sizeof colours / sizeof colours[0]; k++) {
        for (i = 0; i < 4; i++)
            texels[i] = colours[k];
        assert_int_equal(mbc_texture_init(&tex, texels, 2, 2, MBC_PIX_RGB565), MBC_OK);
        for (i = 0; i < 256; i++) {
            uint16_t now;
            memset(inten, (int)i, sizeof inten);
            assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
            assert_int_equal(mbc_render_add_mesh(c.r, &m), MBC_OK);
            assert_int_equal(mbc_render_frame(c.r), MBC_OK);
            now = ((const uint16_t *)(const void *)(c.frame + 15 * c.stride))[20];
            for (ch = 0; ch < 3; ch++) {
                const unsigned shift = ch == 0 ? 11u : ch == 1 ? 5u : 0u, max = ch == 1 ? 63u : 31u;
                const unsigned cin = (colours[k] >> shift) & max, cout = (now >> shift) & max;
                assert_int_equal(cout, (cin * (i + 1) + 128) >> 8);
                assert_true(fabs((double)cout - cin * i / 255.0) <= 0.71);
            }
        }
    }
    tr_close(&c);
}

/* Clear colours in both formats and a stride wider than the row. */
static void test_clear_and_stride(void **state)
{
    int f;
    (void)state;
    for (f = 0; f < 2; f++) {
        tr_ctx c;
        mbc_render_params p;
        size_t stride = (size_t)(37 * (f ? 3 : 2) + 6), y, x;
        uint8_t *buf;
        assert_int_equal(tr_open(&c, 37, 11, 4, f, 8, 8), MBC_OK);
        buf = malloc(stride * 11);
        memset(buf, 0xAB, stride * 11);
        assert_int_equal(mbc_render_set_output(c.r, buf, NULL, stride, 1, NULL, NULL), MBC_OK);
        memset(&p, 0, sizeof(p));
        p.clear_rgb[0] = 0x12;
        p.clear_rgb[1] = 0x34;
        p.clear_rgb[2] = 0x56;
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        for (y = 0; y < 11; y++) {
            const uint8_t *row = buf + y * stride;
            for (x = 0; x < 37; x++) {
                if (f == MBC_PIX_RGB565)
                    assert_int_equal(((const uint16_t *)(const void *)row)[x], r_888_to_565(0x12, 0x34, 0x56));
                else
                    assert_true(row[3 * x] == 0x12 && row[3 * x + 1] == 0x34 && row[3 * x + 2] == 0x56);
            }
            for (x = 37u * (f ? 3u : 2u); x < stride; x++)
                assert_int_equal(row[x], 0xAB); /* padding untouched */
        }
        free(buf);
        tr_close(&c);
    }
}

/* ---- Golden frames ---------------------------------------------------------------------- */
static const char *root(void)
{
    const char *r = getenv("MBC_ROOT");
    return r ? r : ".";
}

static void golden(const char *name, const tr_ctx *c)
{
    char path[1024], out[1024];
    uint8_t *rgb = tr_rgb(c), *ref;
    int w, h, x, bad = 0, maxd = 0;
    long diff = 0;

    snprintf(path, sizeof(path), "%s/tests/golden/render/%s.ppm", root(), name);
    if (getenv("MBC_REGEN_GOLDEN")) {
        assert_int_equal(tr_write_ppm(path, rgb, c->w, c->h), 0);
        print_message("regenerated %s\n", path);
        free(rgb);
        return;
    }
    ref = tr_read_ppm(path, &w, &h);
    if (!ref) {
        print_error("missing golden frame %s (MBC_REGEN_GOLDEN=1 writes it)\n", path);
        free(rgb);
        fail();
    }
    assert_int_equal(w, c->w);
    assert_int_equal(h, c->h);
    for (x = 0; x < w * h * 3; x++) {
        int d = abs(rgb[x] - ref[x]);
        if (d > maxd) maxd = d;
        diff += d != 0;
        bad += d > 2;
    }
    /* small tolerance: no channel off by more than 2, at most 0.5% changed */
    if (bad || diff * 200 > (long)w * h * 3) {
        uint8_t *dimg = malloc((size_t)w * h * 3);
        for (x = 0; x < w * h * 3; x++)
            dimg[x] = (uint8_t)(abs(rgb[x] - ref[x]) * 8 > 255 ? 255 : abs(rgb[x] - ref[x]) * 8);
        snprintf(out, sizeof(out), "%s/build/test-render-golden", root());
        mkdir(out, 0777);
        snprintf(out, sizeof(out), "%s/build/test-render-golden/%s.actual.ppm", root(), name);
        tr_write_ppm(out, rgb, w, h);
        snprintf(out, sizeof(out), "%s/build/test-render-golden/%s.diff.ppm", root(), name);
        tr_write_ppm(out, dimg, w, h);
        print_error("%s: %ld samples differ, %d by more than 2 (max %d); wrote %s\n", name, diff,
                    bad, maxd, out);
        free(dimg);
        free(rgb);
        free(ref);
        fail();
    }
    free(rgb);
    free(ref);
}

static void test_golden_frames(void **state)
{
    static const struct { const char *name; int fmt, band; unsigned mode; double yaw; } cases[] = {
        {"head_nearest_565", MBC_PIX_RGB565, 16, 0, -30},
        {"head_bilinear_lit_888", MBC_PIX_RGB888, 144, S_BILINEAR | S_LIGHT | S_TEX888, 35},
        {"head_back_seam_565", MBC_PIX_RGB565, 7, S_LIGHT, 180},
        {"gouraud_888", MBC_PIX_RGB888, 144, S_UNTEXTURED, 10},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        scene s;
        tr_ctx c;
        scene_make(&s, cases[i].yaw);
        assert_int_equal(tr_open(&c, QW, QH, cases[i].band, cases[i].fmt, 1000, 2000), MBC_OK);
        scene_draw(&c, &s, cases[i].mode);
        golden(cases[i].name, &c);
        tr_close(&c);
        scene_free(&s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_size_and_init),
        cmocka_unit_test(test_camera),
        cmocka_unit_test(test_states_and_errors),
        cmocka_unit_test(test_clear_and_stride),
        cmocka_unit_test(test_depth_cull_light_clear),
        cmocka_unit_test(test_lit_565_modulation),
        cmocka_unit_test(test_bands_equal_whole_frame),
        cmocka_unit_test(test_setup_cache),
        cmocka_unit_test(test_band_memory),
        cmocka_unit_test(test_codec_texture_rows),
        cmocka_unit_test(test_tall_frame_bands),
        cmocka_unit_test(test_double_buffered_bands),
        cmocka_unit_test(test_golden_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
