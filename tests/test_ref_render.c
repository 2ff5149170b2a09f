/* Tests of the OSMesa reference renderer (ports/linux/ref_render.c) and the
 * shared benchmark-scene loader (ports/linux/bench_scene.c).
 *
 * Exact-pixel cases use an identity/orthographic projection and sample points
 * well away from triangle edges and texel boundaries. The benchmark case reads
 * $MBC_SHARED/bench/scene (default ../shared relative to the working
 * directory) and is skipped when that scene is absent. */
#define _POSIX_C_SOURCE 200809L /* mkdtemp, setenv */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "bench_scene.h"
#include "ref_render.h"

#define MAX_W 320
#define MAX_H 240

static mbc_ref_ctx *g_ctx;
static uint8_t g_frame[MAX_W * MAX_H * 3];

static int group_setup(void **state)
{
    (void)state;
    return mbc_ref_init(&g_ctx, MAX_W, MAX_H) == MBC_REF_OK ? 0 : -1;
}

static int group_teardown(void **state)
{
    (void)state;
    mbc_ref_free(g_ctx);
    g_ctx = NULL;
    return 0;
}

static void default_view(mbc_ref_view *v, int w, int h)
{
    memset(v, 0, sizeof(*v));
    v->width = w;
    v->height = h;
    mbc_ref_identity(v->modelview);
    mbc_ref_identity(v->projection);
    v->cull_back = 1;
}

/* Full-screen quad at depth z as two CCW triangles, uv (0,0) bottom-left to
 * (1,1) top-right. pos: 18 floats, uv: 12 floats. */
static void quad(float *pos, float *uv, float z)
{
    static const float xy[6][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, -1}, {1, 1}, {-1, 1}};
    int i;
    for (i = 0; i < 6; i++) {
        pos[3 * i + 0] = xy[i][0];
        pos[3 * i + 1] = xy[i][1];
        pos[3 * i + 2] = z;
        if (uv) {
            uv[2 * i + 0] = (xy[i][0] + 1.0f) * 0.5f;
            uv[2 * i + 1] = (xy[i][1] + 1.0f) * 0.5f;
        }
    }
}

static const uint8_t *px(int w, int x, int y)
{
    return g_frame + ((size_t)y * (size_t)w + (size_t)x) * 3u;
}

static void assert_px(int w, int x, int y, int r, int g, int b, int tol)
{
    const uint8_t *p = px(w, x, y);
    if (abs(p[0] - r) > tol || abs(p[1] - g) > tol || abs(p[2] - b) > tol) {
        print_error("pixel (%d,%d) = (%d,%d,%d), expected (%d,%d,%d) +-%d\n", x, y, p[0], p[1],
                    p[2], r, g, b, tol);
        fail();
    }
}

/* 2x2 checker, nearest, 8x8 frame: every output quadrant is one texel, image
 * row 0 (top) appears at the top of the frame. */
static void test_checker_quad_nearest(void **state)
{
    static const uint8_t texels[12] = {200, 0, 0, 0, 200, 0,     /* top: red, green */
                                       0, 0, 200, 250, 250, 250}; /* bottom: blue, white */
    float pos[18], uv[12];
    mbc_ref_view v;
    mbc_ref_mesh m;
    mbc_ref_texture t = {2, 2, texels, 0};
    int x, y;
    (void)state;

    quad(pos, uv, 0.0f);
    m.tri_count = 2;
    m.pos = pos;
    m.uv = uv;
    m.rgb = NULL;
    default_view(&v, 8, 8);
    v.clear_rgb[0] = 1;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    for (y = 0; y < 8; y++) {
        for (x = 0; x < 8; x++) {
            const uint8_t *e = texels + ((y / 4) * 2 + (x / 4)) * 3;
            assert_px(8, x, y, e[0], e[1], e[2], 0);
        }
    }
    assert_int_equal(mbc_ref_count_covered(g_frame, 8, 8, v.clear_rgb), 64);
}

/* Untextured triangle, constant vertex colour, on a non-black clear colour. */
static void test_flat_triangle(void **state)
{
    static const float pos[9] = {-1, -1, 0, 1, -1, 0, -1, 1, 0}; /* CCW, lower-left half */
    static const float rgb[9] = {1.0f, 128.0f / 255.0f, 0.0f, 1.0f, 128.0f / 255.0f, 0.0f,
                                 1.0f, 128.0f / 255.0f, 0.0f};
    mbc_ref_view v;
    mbc_ref_mesh m = {1, pos, NULL, rgb};
    int x, y;
    (void)state;

    default_view(&v, 16, 8);
    v.clear_rgb[0] = 10;
    v.clear_rgb[1] = 20;
    v.clear_rgb[2] = 30;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    for (y = 0; y < 8; y++) {
        for (x = 0; x < 16; x++) {
            /* window coordinates: wy = 7 - y; centre (x+.5, wy+.5); edge
             * x/16 + wy/8 = 1 in the frame's unit square */
            double e = (x + 0.5) / 16.0 + (7 - y + 0.5) / 8.0;
            if (e < 0.9)
                assert_px(16, x, y, 255, 128, 0, 0);
            else if (e > 1.1)
                assert_px(16, x, y, 10, 20, 30, 0);
        }
    }
    /* Area half of 128 px: within the tie band either way. */
    {
        long c = mbc_ref_count_covered(g_frame, 16, 8, v.clear_rgb);
        assert_true(c >= 56 && c <= 72);
    }
}

/* Back-face culling (CW triangle) and GL_LESS depth (nearer wins, equal
 * depth keeps the first). */
static void test_cull_and_depth(void **state)
{
    static const float cw[9] = {-1, -1, 0, -1, 1, 0, 1, -1, 0};
    float pos[36];
    float rgb[36];
    mbc_ref_view v;
    mbc_ref_mesh m = {1, cw, NULL, NULL};
    int i;
    (void)state;

    default_view(&v, 8, 8);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 8, 8, v.clear_rgb), 0);
    v.cull_back = 0;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_px(8, 0, 7, 255, 255, 255, 0);
    assert_px(8, 7, 0, 0, 0, 0, 0);

    /* Near (z = -0.5, green) drawn first, far (z = 0.5, red) second. */
    v.cull_back = 1;
    quad(pos, NULL, -0.5f);
    quad(pos + 18, NULL, 0.5f);
    for (i = 0; i < 12; i++) {
        rgb[3 * i + 0] = i < 6 ? 0.0f : 1.0f;
        rgb[3 * i + 1] = i < 6 ? 1.0f : 0.0f;
        rgb[3 * i + 2] = 0.0f;
    }
    m.tri_count = 4;
    m.pos = pos;
    m.rgb = rgb;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_px(8, 3, 3, 0, 255, 0, 0);
    /* Same depth twice: GL_LESS keeps the first (green). */
    quad(pos + 18, NULL, -0.5f);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 8, 8, (const uint8_t[3]){0, 255, 0}), 0);
    /* Outside the depth range [-1, 1] (z = 2): clipped away. */
    quad(pos, NULL, 2.0f);
    m.tri_count = 2;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 8, 8, v.clear_rgb), 0);
}

/* 2x1 texture [0, 240] on a 4x1 frame: texel-centre arithmetic of the
 * nearest/linear filters and of the s wrap modes. */
static void test_filter_and_wrap(void **state)
{
    static const uint8_t texels[6] = {0, 0, 0, 240, 240, 240};
    static const int expect[3][4] = {
        {0, 0, 240, 240},    /* nearest */
        {0, 60, 180, 240},   /* linear, clamp to edge */
        {60, 60, 180, 180}}; /* linear, repeat */
    float pos[18], uv[12];
    mbc_ref_view v;
    mbc_ref_mesh m = {2, pos, uv, NULL};
    mbc_ref_texture t = {2, 1, texels, 0};
    int mode, x;
    (void)state;

    quad(pos, uv, 0.0f);
    for (mode = 0; mode < 3; mode++) {
        default_view(&v, 4, 1);
        v.filter_linear = mode > 0;
        v.wrap_s_repeat = mode == 2;
        v.wrap_t_repeat = 1;
        assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
        for (x = 0; x < 4; x++) {
            int e = expect[mode][x];
            assert_px(4, x, 0, e, e, e, mode ? 1 : 0);
        }
    }
}

/* GL_REPLACE ignores the vertex colour; GL_MODULATE multiplies by it. */
static void test_replace_modulate(void **state)
{
    static const uint8_t texel[3] = {200, 100, 50};
    float pos[18], uv[12], rgb[18];
    mbc_ref_view v;
    mbc_ref_mesh m = {2, pos, uv, rgb};
    mbc_ref_texture t = {1, 1, texel, 0};
    int i;
    (void)state;

    quad(pos, uv, 0.0f);
    for (i = 0; i < 6; i++) {
        rgb[3 * i + 0] = 1.0f;
        rgb[3 * i + 1] = 0.5f;
        rgb[3 * i + 2] = 0.0f;
    }
    default_view(&v, 4, 4);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(4, 1, 1, 200, 100, 50, 0);
    v.texture_modulate = 1;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(4, 1, 1, 200, 50, 0, 1);
    m.rgb = NULL; /* white */
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(4, 2, 2, 200, 100, 50, 0);
}

/* cache_key: same key skips the upload; key 0 always uploads. */
static void test_texture_cache(void **state)
{
    uint8_t texel[3] = {10, 20, 30};
    float pos[18], uv[12];
    mbc_ref_view v;
    mbc_ref_mesh m = {2, pos, uv, NULL};
    mbc_ref_texture t = {1, 1, texel, 7};
    (void)state;

    quad(pos, uv, 0.0f);
    default_view(&v, 2, 2);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(2, 0, 0, 10, 20, 30, 0);
    texel[0] = 99;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(2, 0, 0, 10, 20, 30, 0);
    t.cache_key = 0;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    assert_px(2, 0, 0, 99, 20, 30, 0);
}

static void test_render_errors(void **state)
{
    float pos[18], uv[12];
    uint8_t texel[3] = {1, 2, 3};
    mbc_ref_view v;
    mbc_ref_mesh m = {2, pos, uv, NULL};
    mbc_ref_texture t = {1, 1, texel, 0};
    mbc_ref_ctx *c = (mbc_ref_ctx *)&v;
    (void)state;

    quad(pos, uv, 0.0f);
    assert_int_equal(mbc_ref_init(NULL, 8, 8), MBC_REF_EINVAL);
    assert_int_equal(mbc_ref_init(&c, 0, 8), MBC_REF_ESIZE);
    assert_null(c);
    default_view(&v, MAX_W + 1, 8);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_ESIZE);
    default_view(&v, 8, 0);
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_ESIZE);
    default_view(&v, 8, 8);
    assert_int_equal(mbc_ref_render(NULL, &v, &m, NULL, g_frame), MBC_REF_EINVAL);
    assert_int_equal(mbc_ref_render(g_ctx, NULL, &m, NULL, g_frame), MBC_REF_EINVAL);
    assert_int_equal(mbc_ref_render(g_ctx, &v, NULL, NULL, g_frame), MBC_REF_EINVAL);
    m.tri_count = -1;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_EINVAL);
    m.tri_count = 2;
    m.uv = NULL;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_EINVAL);
    m.uv = uv;
    t.rgb = NULL;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_EINVAL);
    t.rgb = texel;
    t.width = 1 << 20; /* above GL_MAX_TEXTURE_SIZE: refused before reading pixels */
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_ESIZE);
    t.width = 1;
    /* Still usable after the errors; empty mesh = cleared frame; no read-back. */
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, NULL), MBC_REF_OK);
    m.tri_count = 0;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 8, 8, v.clear_rgb), 0);
    assert_string_not_equal(mbc_ref_strerror(MBC_REF_EGL), "unknown error");
    mbc_ref_free(NULL);
}

/* A second context alongside the first, with its own size limit. */
static void test_second_context(void **state)
{
    static const float pos[9] = {-1, -1, 0, 3, -1, 0, -1, 3, 0}; /* covers all */
    mbc_ref_ctx *c2 = NULL;
    mbc_ref_view v;
    mbc_ref_mesh m = {1, pos, NULL, NULL};
    (void)state;

    assert_int_equal(mbc_ref_init(&c2, 4, 4), MBC_REF_OK);
    assert_int_equal(mbc_ref_depth_bits(c2), 16);
    assert_true(strlen(mbc_ref_renderer_name(c2)) > 0);
    default_view(&v, 4, 4);
    assert_int_equal(mbc_ref_render(c2, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 4, 4, v.clear_rgb), 16);
    v.width = 5;
    assert_int_equal(mbc_ref_render(c2, &v, &m, NULL, g_frame), MBC_REF_ESIZE);
    mbc_ref_free(c2);
    /* The group context still works after another was destroyed. */
    v.width = 4;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, NULL, g_frame), MBC_REF_OK);
    assert_int_equal(mbc_ref_count_covered(g_frame, 4, 4, v.clear_rgb), 16);
}

static void test_projection_helpers(void **state)
{
    mbc_bench_scene s;
    float m[16], f[16];
    int i;
    (void)state;

    memset(&s, 0, sizeof(s));
    s.fovy_deg = 30.0;
    s.znear = 4.0;
    s.zfar = 9.0;
    assert_int_equal(mbc_bench_projection(&s, 176, 144, m), MBC_BENCH_OK);
    assert_float_equal(m[5], 3.7320508f, 1e-5f);
    assert_float_equal(m[0], 3.7320508f * 144.0f / 176.0f, 1e-5f);
    assert_float_equal(m[10], -13.0f / 5.0f, 1e-6f);
    assert_float_equal(m[14], -72.0f / 5.0f, 1e-5f);
    assert_float_equal(m[11], -1.0f, 0.0f);
    {
        double t = 4.0 * 0.26794919243112270; /* tan(15 deg) */
        double r = t * 176.0 / 144.0;
        mbc_ref_frustum(f, -r, r, -t, t, 4.0, 9.0);
        for (i = 0; i < 16; i++)
            assert_float_equal(m[i], f[i], 1e-6f);
    }
    assert_int_equal(mbc_bench_projection(&s, 0, 144, m), MBC_BENCH_EINVAL);
    s.zfar = 3.0;
    assert_int_equal(mbc_bench_projection(&s, 176, 144, m), MBC_BENCH_EINVAL);
    mbc_ref_ortho(f, -1, 1, -1, 1, -1, 1);
    mbc_ref_identity(m);
    m[10] = -1.0f;
    for (i = 0; i < 16; i++)
        assert_float_equal(m[i], f[i], 0.0f);
}

/* ---- scene loader error paths (temporary files) ---------------------------- */

static char g_tmpdir[64];

static void write_file(const char *name, const char *text, size_t len)
{
    char path[256];
    FILE *f;
    snprintf(path, sizeof(path), "%s/%s", g_tmpdir, name);
    f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

static void remove_file(const char *name)
{
    char path[256];
    snprintf(path, sizeof(path), "%s/%s", g_tmpdir, name);
    remove(path);
}

#define WRITE(name, text) write_file(name, text, sizeof(text) - 1)

static const char good_obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                               "f 1/1 2/2 3/3\nf 1/1/1 -2/-2 -1/-1\n";
static const char good_ppm[] = "P6\n# c\n2 1\n255\n\x01\x02\x03\x04\x05\x06";
static const char good_poses[] = "# poses\n0 1 2 3 1 0 0 0 0 1 0 0 0 0 1 0 0 0 -6 1\n"
                                 "1 1 2 3 1 0 0 0 0 1 0 0 0 0 1 0 0 0 -6 1\n";
static const char good_camera[] = "fovy_deg 30\nznear 4\nzfar 9\nclear_rgb 1 2 3\ncull back\n";

static void write_good_scene(void)
{
    WRITE("head.obj", good_obj);
    WRITE("head.ppm", good_ppm);
    WRITE("poses.txt", good_poses);
    WRITE("camera.txt", good_camera);
}

static int tmp_setup(void **state)
{
    (void)state;
    snprintf(g_tmpdir, sizeof(g_tmpdir), "/tmp/mbc_test_ref_XXXXXX");
    return mkdtemp(g_tmpdir) ? 0 : -1;
}

static int tmp_teardown(void **state)
{
    (void)state;
    remove_file("head.obj");
    remove_file("head.ppm");
    remove_file("poses.txt");
    remove_file("camera.txt");
    rmdir(g_tmpdir);
    return 0;
}

static int load_expect_fail(void)
{
    mbc_bench_scene s;
    static const mbc_bench_scene zero;
    int err = mbc_bench_scene_load(&s, g_tmpdir);
    assert_true(err < 0);
    assert_memory_equal(&s, &zero, sizeof(s)); /* nothing left allocated */
    return err;
}

static void test_scene_small_ok(void **state)
{
    mbc_bench_scene s;
    (void)state;
    write_good_scene();
    assert_int_equal(mbc_bench_scene_load(&s, g_tmpdir), MBC_BENCH_OK);
    assert_int_equal(s.vert_count, 3);
    assert_int_equal(s.texcoord_count, 3);
    assert_int_equal(s.tri_count, 2);
    assert_int_equal(s.tri_v[3], 0);
    assert_int_equal(s.tri_v[4], 1);
    assert_int_equal(s.tri_v[5], 2);
    assert_float_equal(s.tri_pos[9 + 3], 1.0f, 0.0f);
    assert_float_equal(s.tri_uv[6 + 5], 1.0f, 0.0f);
    assert_int_equal(s.tex_width, 2);
    assert_int_equal(s.tex_height, 1);
    assert_int_equal(s.tex_rgb[5], 6);
    assert_int_equal(s.pose_count, 2);
    assert_float_equal(s.poses[1].modelview[14], -6.0f, 0.0f);
    assert_float_equal(s.poses[1].roll_deg, 3.0f, 0.0f);
    assert_int_equal(s.clear_rgb[2], 3);
    assert_true(s.zfar == 9.0);
    mbc_bench_scene_free(&s);
    mbc_bench_scene_free(&s); /* idempotent */
    mbc_bench_scene_free(NULL);
}

static void test_scene_errors(void **state)
{
    static const struct {
        const char *file, *text;
        int err;
    } cases[] = {
        {"head.obj", "v 0 0\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 x\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 0\nvt 0\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 0\nvt 0 0\nf 1/1 1/1 1/1 1/1\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 0\nvt 0 0\nf 1 1 1\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 0\nvt 0 0\nf 1/1 1/1 2/1\n", MBC_BENCH_ERANGE},
        {"head.obj", "v 0 0 0\nvt 0 0\nf 1/1 1/1 1/0\n", MBC_BENCH_ERANGE},
        {"head.obj", "v 0 0 0\nvt 0 0\nf 1/1 1/1\n", MBC_BENCH_EFORMAT},
        {"head.obj", "v 0 0 0\nv 1e999 0 0\n", MBC_BENCH_EFORMAT},
        {"head.obj", "# empty\n", MBC_BENCH_EFORMAT},
        {"head.ppm", "P3\n1 1\n255\n1 2 3\n", MBC_BENCH_EFORMAT},
        {"head.ppm", "P6\n2 1\n255\n\x01\x02\x03", MBC_BENCH_EFORMAT},
        {"head.ppm", "P6\n2 1\n65535\n", MBC_BENCH_EFORMAT},
        {"head.ppm", "P6\n0 1\n255\n", MBC_BENCH_ERANGE},
        {"head.ppm", "P6\n2", MBC_BENCH_EFORMAT},
        {"head.ppm", "", MBC_BENCH_EFORMAT},
        {"poses.txt", "0 1 2 3 4\n", MBC_BENCH_EFORMAT},
        {"poses.txt", "1 1 2 3 1 0 0 0 0 1 0 0 0 0 1 0 0 0 -6 1\n", MBC_BENCH_ERANGE},
        {"poses.txt", "0 1 2 3 1 0 0 0 0 1 0 0 0 0 1 0 0 0 -6 1 7\n", MBC_BENCH_EFORMAT},
        {"poses.txt", "# none\n", MBC_BENCH_EFORMAT},
        {"camera.txt", "fovy_deg 30\nznear 4\n", MBC_BENCH_EFORMAT},
        {"camera.txt", "fovy_deg 30\nznear 4\nzfar 2\n", MBC_BENCH_ERANGE},
        {"camera.txt", "fovy_deg abc\nznear 4\nzfar 9\n", MBC_BENCH_EFORMAT},
        {"camera.txt", "fovy_deg 30\nznear 4\nzfar 9\nclear_rgb 1 2 300\n", MBC_BENCH_EFORMAT},
    };
    size_t i;
    char longline[5000];
    (void)state;

    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        write_good_scene();
        write_file(cases[i].file, cases[i].text, strlen(cases[i].text));
        if (load_expect_fail() != cases[i].err) {
            print_error("case %u (%s: %s)\n", (unsigned)i, cases[i].file, cases[i].text);
            fail();
        }
    }
    /* Over-long line. */
    write_good_scene();
    memset(longline, ' ', sizeof(longline));
    memcpy(longline, "v 0 0 0", 7);
    longline[sizeof(longline) - 1] = '\n';
    write_file("head.obj", longline, sizeof(longline));
    assert_int_equal(load_expect_fail(), MBC_BENCH_EFORMAT);
    /* Each missing file. */
    write_good_scene();
    remove_file("camera.txt");
    assert_int_equal(load_expect_fail(), MBC_BENCH_EIO);
    remove_file("head.obj");
    assert_int_equal(load_expect_fail(), MBC_BENCH_EIO);
    write_good_scene();
    remove_file("head.ppm");
    assert_int_equal(load_expect_fail(), MBC_BENCH_EIO);
    write_good_scene();
    remove_file("poses.txt");
    assert_int_equal(load_expect_fail(), MBC_BENCH_EIO);
    {
        mbc_bench_scene s;
        assert_int_equal(mbc_bench_scene_load(&s, "/nonexistent/mbc/scene"), MBC_BENCH_EIO);
        assert_int_equal(mbc_bench_scene_load(NULL, g_tmpdir), MBC_BENCH_EINVAL);
        assert_int_equal(mbc_bench_scene_load(&s, NULL), MBC_BENCH_EINVAL);
    }
}

/* ---- the shared benchmark scene --------------------------------------------- */

static int scene_dir(char *buf, size_t size)
{
    const char *shared = getenv("MBC_SHARED");
    struct stat st;
    int n = snprintf(buf, size, "%s/bench/scene", shared && *shared ? shared : "../shared");
    if (n < 0 || (size_t)n >= size)
        return -1;
    {
        char obj[4200];
        snprintf(obj, sizeof(obj), "%s/head.obj", buf);
        if (stat(obj, &st) != 0)
            return -1;
    }
    return 0;
}

static void test_bench_scene_pose0(void **state)
{
    char dir[4096];
    mbc_bench_scene s;
    mbc_ref_view v;
    mbc_ref_mesh m;
    mbc_ref_texture t;
    long covered_linear, covered_nearest, covered_nocull;
    (void)state;

    if (scene_dir(dir, sizeof(dir)) != 0) {
        print_message("benchmark scene not found (set MBC_SHARED): skipped\n");
        skip();
    }
    assert_int_equal(mbc_bench_scene_load(&s, dir), MBC_BENCH_OK);
    assert_int_equal(s.vert_count, 496);
    assert_int_equal(s.texcoord_count, 565);
    assert_int_equal(s.tri_count, 988);
    assert_int_equal(s.tex_width, 256);
    assert_int_equal(s.tex_height, 128);
    assert_int_equal(s.pose_count, 60);
    assert_true(s.fovy_deg == 30.0 && s.znear == 4.0 && s.zfar == 9.0);

    memset(&v, 0, sizeof(v));
    v.width = 176;
    v.height = 144;
    v.cull_back = 1;
    v.filter_linear = 1;
    v.wrap_s_repeat = 1;
    memcpy(v.clear_rgb, s.clear_rgb, 3);
    memcpy(v.modelview, s.poses[0].modelview, sizeof(v.modelview));
    assert_int_equal(mbc_bench_projection(&s, 176, 144, v.projection), MBC_BENCH_OK);
    m.tri_count = s.tri_count;
    m.pos = s.tri_pos;
    m.uv = s.tri_uv;
    m.rgb = NULL;
    t.width = s.tex_width;
    t.height = s.tex_height;
    t.rgb = s.tex_rgb;
    t.cache_key = 0;

    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    covered_linear = mbc_ref_count_covered(g_frame, 176, 144, v.clear_rgb);
    print_message("pose 0 QCIF: %ld px covered (linear)\n", covered_linear);
    /* README: about 4,780 px on average over the 60 poses. */
    assert_true(covered_linear > 4000 && covered_linear < 5600);
    /* The head is centred: the middle pixel is covered, the corners are not. */
    assert_true(mbc_ref_count_covered(px(176, 88, 72), 1, 1, v.clear_rgb) == 1);
    assert_true(mbc_ref_count_covered(px(176, 0, 0), 1, 1, v.clear_rgb) == 0);
    assert_true(mbc_ref_count_covered(px(176, 175, 143), 1, 1, v.clear_rgb) == 0);

    v.filter_linear = 0;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    covered_nearest = mbc_ref_count_covered(g_frame, 176, 144, v.clear_rgb);
    assert_int_equal(covered_nearest, covered_linear); /* texture has no black texel */

    /* Closed mesh: culling changes no pixel count (depth hides back faces). */
    v.cull_back = 0;
    assert_int_equal(mbc_ref_render(g_ctx, &v, &m, &t, g_frame), MBC_REF_OK);
    covered_nocull = mbc_ref_count_covered(g_frame, 176, 144, v.clear_rgb);
    assert_int_equal(covered_nocull, covered_linear);
    mbc_bench_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest render_tests[] = {
        cmocka_unit_test(test_checker_quad_nearest),
        cmocka_unit_test(test_flat_triangle),
        cmocka_unit_test(test_cull_and_depth),
        cmocka_unit_test(test_filter_and_wrap),
        cmocka_unit_test(test_replace_modulate),
        cmocka_unit_test(test_texture_cache),
        cmocka_unit_test(test_render_errors),
        cmocka_unit_test(test_second_context),
        cmocka_unit_test(test_bench_scene_pose0),
    };
    const struct CMUnitTest scene_tests[] = {
        cmocka_unit_test(test_projection_helpers),
        cmocka_unit_test(test_scene_small_ok),
        cmocka_unit_test(test_scene_errors),
    };
    int fails = 0;
    fails += cmocka_run_group_tests_name("ref_render", render_tests, group_setup, group_teardown);
    fails += cmocka_run_group_tests_name("bench_scene", scene_tests, tmp_setup, tmp_teardown);
    return fails ? 1 : 0;
}
