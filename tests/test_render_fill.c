/* Coverage and fill rule of the rasteriser (src/raster_setup.c): counting
 * mode (MBC_RENDER_COUNT) writes one increment per covered pixel, compared
 * with an exact integer reference computed from the renderer's own Q8
 * vertices; closed meshes from many angles, fans, shared edges through pixel
 * centres, near-plane and screen-edge clipping, degenerate and huge
 * triangles. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "test_render_common.h"
#include "support/testutil.h"

#define W 96
#define H 80

static mbc_render_params count_params(int cull)
{
    mbc_render_params p;
    memset(&p, 0, sizeof(p));
    p.flags = MBC_RENDER_COUNT | (cull ? 0u : MBC_RENDER_NO_CULL);
    return p;
}

/* Render mesh m (eye positions e) in counting mode; check every pixel
 * against the exact reference over the kept triangles; returns the number
 * of covered pixels. */
static long count_and_check(tr_ctx *c, const tr_mesh *m, const int32_t *e, int cull,
                            unsigned *maxcount)
{
    mbc_render_params p = count_params(cull);
    mbc_render_mesh mesh;
    unsigned *ref = calloc((size_t)c->w * c->h, sizeof(unsigned));
    long covered = 0;
    uint32_t t;
    int x, y;

    memset(&mesh, 0, sizeof(mesh));
    mesh.vertex_count = (uint32_t)m->nv;
    mesh.triangle_count = (uint32_t)m->nt;
    mesh.pos_q16 = e;
    mesh.tris = m->tris;
    assert_int_equal(mbc_render_begin(c->r, &p), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c->r, &mesh), MBC_OK);
    /* reference: every stored triangle, exact rule */
    for (t = 0; t < c->r->ntri; t++) {
        int32_t a[2], b[2], d[2], u[3], v[3];
        int idx[3];
        assert_true(r_kept_corners(c->r, t, idx, u, v));
        tr_vert_q8(c->r, (uint32_t)idx[0], a);
        tr_vert_q8(c->r, (uint32_t)idx[1], b);
        tr_vert_q8(c->r, (uint32_t)idx[2], d);
        for (y = 0; y < c->h; y++)
            for (x = 0; x < c->w; x++)
                ref[y * c->w + x] += (unsigned)tr_covers(a, b, d, x, y);
    }
    assert_int_equal(mbc_render_frame(c->r), MBC_OK);
    *maxcount = 0;
    for (y = 0; y < c->h; y++)
        for (x = 0; x < c->w; x++) {
            unsigned got = tr_count(c, x, y);
            if (got != ref[y * c->w + x]) {
                print_error("pixel (%d,%d): %u writes, reference %u\n", x, y, got,
                            ref[y * c->w + x]);
                free(ref);
                fail();
            }
            if (got > *maxcount)
                *maxcount = got;
            covered += got != 0;
        }
    free(ref);
    return covered;
}

/* A closed convex mesh from many angles: every pixel is written exactly
 * once with back faces culled and exactly twice (front and back layer)
 * without culling; no cracks, no double writes along shared edges. */
static void test_closed_meshes(void **state)
{
    tr_mesh meshes[2];
    tr_ctx c;
    int k, i, n = tu_under_valgrind() ? 12 : 40;
    mbc_render_camera cam = tr_camera(W, H, 1.0, 20.0, 60.0);
    (void)state;

    meshes[0] = tr_cube(3);
    meshes[1] = tr_uv_sphere(9, 14, 1.0, 1.2, 0.9);
    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB565, 1000, 1000), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    for (k = 0; k < 2; k++) {
        for (i = 0; i < n; i++) {
            tr_pose ps = tr_pose_make(37.0 * i, 23.0 * i + 7, 11.0 * i, 0.3 * sin(i), 0.2 * cos(i),
                                      4.0 + 0.5 * sin(0.7 * i));
            int32_t *e = tr_eye_q16(&meshes[k], &ps);
            unsigned m1, m2;
            long c1 = count_and_check(&c, &meshes[k], e, 1, &m1);
            long c2 = count_and_check(&c, &meshes[k], e, 0, &m2);
            assert_true(c1 > 200);         /* the mesh is on screen */
            assert_int_equal(m1, 1);       /* one front layer */
            assert_int_equal(m2, 2);       /* front and back layers */
            assert_int_equal(c1, c2);      /* the same silhouette */
            free(e);
        }
    }
    tr_close(&c);
    tr_mesh_free(&meshes[0]);
    tr_mesh_free(&meshes[1]);
}

/* Eye-space triangles from screen-pixel coordinates at depth z (x right,
 * y down in pixels) for the camera of set_screen_camera(). */
static void set_screen_camera(tr_ctx *c)
{
    /* D = 1, h_x = W/2 / 100, h_y = H/2 / 100: at z = 100 one unit is one pixel */
    mbc_render_camera cam;
    cam.near_q16 = tr_q16(1.0);
    cam.far_q16 = tr_q16(250.0);
    cam.hx_q16 = tr_q16((double)c->w / 2 / 100.0);
    cam.hy_q16 = tr_q16((double)c->h / 2 / 100.0);
    assert_int_equal(mbc_render_set_camera(c->r, &cam), MBC_OK);
}

static void screen_to_eye(const tr_ctx *c, double sx, double sy, int32_t e[3])
{
    e[0] = tr_q16(sx - c->w / 2.0);
    e[1] = tr_q16(c->h / 2.0 - sy);
    e[2] = tr_q16(100.0);
}

/* A fan of triangles around a point, at a pixel centre and at a pixel
 * corner: exactly one write per covered pixel, the centre pixel included. */
static void test_fan(void **state)
{
    tr_ctx c;
    int k, variant;
    (void)state;

    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB888, 64, 64), MBC_OK);
    set_screen_camera(&c);
    for (variant = 0; variant < 3; variant++) {
        double cx = variant == 0 ? 40.5 : variant == 1 ? 40.0 : 40.37, cy = variant == 0 ? 30.5 : 30.0;
        int32_t e[3 * 17];
        uint16_t tris[3 * 16];
        tr_mesh m;
        unsigned mx;
        long cov;
        screen_to_eye(&c, cx, cy, e);
        for (k = 0; k < 16; k++) {
            double a = 2 * TR_PI * k / 16 + 0.1 * variant;
            screen_to_eye(&c, cx + 20 * cos(a), cy + 17 * sin(a), e + 3 * (k + 1));
            /* CCW on screen as the viewer sees it (y up): decreasing angle in y-down */
            tris[3 * k] = 0;
            tris[3 * k + 1] = (uint16_t)(1 + (k + 1) % 16);
            tris[3 * k + 2] = (uint16_t)(1 + k);
        }
        m.nv = 17;
        m.nt = 16;
        m.p = NULL;
        m.tris = tris;
        cov = count_and_check(&c, &m, e, 1, &mx);
        assert_int_equal(mx, 1);
        assert_true(cov > 900 && cov < 1200); /* ~ pi 20 17 */
        assert_int_equal(tr_count(&c, (int)cx, (int)cy), 1);
    }
    tr_close(&c);
}

/* Two triangles sharing a diagonal that passes exactly through pixel
 * centres, and axis-aligned edges exactly on centres: the tie rule decides,
 * every pixel once, the stated rule (left and bottom edges in). */
static void test_ties(void **state)
{
    tr_ctx c;
    int32_t e[12];
    uint16_t tris[6] = {0, 2, 1, 0, 3, 2};
    tr_mesh m;
    unsigned mx;
    int x, y;
    (void)state;

    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB565, 16, 16), MBC_OK);
    set_screen_camera(&c);
    /* square with corners on pixel centres: x 10.5 .. 30.5, y 5.5 .. 25.5 */
    screen_to_eye(&c, 10.5, 5.5, e);
    screen_to_eye(&c, 30.5, 5.5, e + 3);
    screen_to_eye(&c, 30.5, 25.5, e + 6);
    screen_to_eye(&c, 10.5, 25.5, e + 9);
    m.nv = 4;
    m.nt = 2;
    m.tris = tris;
    assert_int_equal(count_and_check(&c, &m, e, 1, &mx), 20 * 20);
    assert_int_equal(mx, 1);
    /* left column (x = 10) in, right column (x = 30) out; top row (y = 5)
     * out, bottom row (y = 25) in: OpenGL/llvmpipe's rule in row-down output */
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            assert_int_equal(tr_count(&c, x, y), (x >= 10 && x < 30 && y > 5 && y <= 25) ? 1 : 0);
    tr_close(&c);
}

/* Random triangles partly off screen (inside the guard band) and random
 * strips sharing edges, in both winding orders without culling. */
static void test_random_and_offscreen(void **state)
{
    tr_ctx c;
    int i, n = tu_under_valgrind() ? 40 : 200;
    uint32_t seed = 12345;
    (void)state;

    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB565, 64, 64), MBC_OK);
    set_screen_camera(&c);
    for (i = 0; i < n; i++) {
        int32_t e[3 * 8];
        uint16_t tris[3 * 6];
        tr_mesh m;
        unsigned mx;
        int k;
        for (k = 0; k < 8; k++) {
            double sx, sy;
            seed = seed * 1664525u + 1013904223u;
            sx = -60.0 + (seed >> 8) % 21600 / 100.0;  /* -60 .. 156 */
            seed = seed * 1664525u + 1013904223u;
            sy = -50.0 + (seed >> 8) % 18000 / 100.0;  /* -50 .. 130 */
            if (i % 3 == 0) { /* snap some to pixel centres and corners */
                sx = floor(sx) + ((k & 1) ? 0.5 : 0.0);
                sy = floor(sy) + ((k & 2) ? 0.5 : 0.0);
            }
            screen_to_eye(&c, sx, sy, e + 3 * k);
        }
        for (k = 0; k < 6; k++) { /* a strip: triangles k, k+1, k+2 */
            tris[3 * k] = (uint16_t)k;
            tris[3 * k + 1] = (uint16_t)((k & 1) ? k + 2 : k + 1);
            tris[3 * k + 2] = (uint16_t)((k & 1) ? k + 1 : k + 2);
        }
        m.nv = 8;
        m.nt = 6;
        m.tris = tris;
        (void)count_and_check(&c, &m, e, 0, &mx);
    }
    tr_close(&c);
}

/* Triangles under a pixel and a half wide (some across the screen's left
 * or right edge, some with corners within 2/256 px of a centre), many of
 * them between two columns' centres (which mbc_render_add_mesh rejects before any set-up):
 * the pixels of every one of the mesh's triangles, rejected or kept, are
 * exactly those written (a kept-only reference would not see a rejected
 * triangle that covered a pixel). */
static void test_narrow_triangles(void **state)
{
    tr_ctx c;
    int i, k, x, y, n = tu_under_valgrind() ? 40 : 300;
    uint32_t seed = 777;
    unsigned *ref = calloc((size_t)W * H, sizeof(unsigned));
    unsigned long rejected = 0, kept = 0;
    (void)state;

    assert_non_null(ref);
    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB565, 64, 64), MBC_OK);
    set_screen_camera(&c);
    for (i = 0; i < n; i++) {
        int32_t e[3 * 8];
        uint16_t tris[3 * 6];
        mbc_render_params p = count_params(0);
        mbc_render_mesh mesh;
        mbc_render_stats st;
        for (k = 0; k < 8; k++) {
            double sx, sy;
            /* within 1.5 px: inside, across the left and across the right screen edge */
            const double x0 = i % 5 == 1 ? -0.8 : i % 5 == 2 ? W - 0.7 : 10.0 + (i % 70);
            seed = seed * 1664525u + 1013904223u;
            sx = x0 + (seed >> 8) % 150 / 100.0;
            seed = seed * 1664525u + 1013904223u;
            sy = 5.0 + (seed >> 8) % 6000 / 100.0;
            if (i % 4 == 0 && (k & 1))  /* on a centre, or up to 2/256 px beside it */
                sx = floor(sx) + 0.5 + (double)((int)((seed >> 4) % 5u) - 2) / 256.0;
            screen_to_eye(&c, sx, sy, e + 3 * k);
        }
        for (k = 0; k < 6; k++) {
            tris[3 * k] = (uint16_t)k;
            tris[3 * k + 1] = (uint16_t)(k + 1);
            tris[3 * k + 2] = (uint16_t)(k + 2);
        }
        memset(&mesh, 0, sizeof(mesh));
        mesh.vertex_count = 8;
        mesh.triangle_count = 6;
        mesh.pos_q16 = e;
        mesh.tris = tris;
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
        memset(ref, 0, (size_t)W * H * sizeof *ref);
        for (k = 0; k < 6; k++) {
            int32_t a[2], b[2], d[2];
            tr_vert_q8(c.r, tris[3 * k], a);
            tr_vert_q8(c.r, tris[3 * k + 1], b);
            tr_vert_q8(c.r, tris[3 * k + 2], d);
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++)
                    ref[y * W + x] += (unsigned)tr_covers(a, b, d, x, y);
        }
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++)
                if (tr_count(&c, x, y) != ref[y * W + x]) {
                    print_error("mesh %d, pixel (%d,%d): %u writes, reference %u\n", i, x, y,
                                tr_count(&c, x, y), ref[y * W + x]);
                    free(ref);
                    fail();
                }
        mbc_render_get_stats(c.r, &st);
        rejected += st.rejected;
        kept += st.kept;
    }
    free(ref);
    tr_close(&c);
    /* both cases occur (the rejection is exercised, not vacuous): about 1.8
     * rejected and 4.2 kept a mesh */
    print_message("# %d meshes: %lu triangles rejected, %lu kept\n", n, rejected, kept);
    assert_true(rejected >= (unsigned long)n / 2 && kept >= (unsigned long)n);
}

/* Degenerate input: zero area, repeated vertices, collinear points, slivers
 * thinner than a pixel; nothing crashes and the exact reference holds. */
static void test_degenerate(void **state)
{
    tr_ctx c;
    int32_t e[3 * 6];
    uint16_t tris[3 * 5] = {0, 0, 1, 0, 1, 2, 3, 4, 5, 0, 2, 1, 3, 5, 4};
    tr_mesh m;
    unsigned mx;
    mbc_render_stats st;
    (void)state;

    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB565, 16, 16), MBC_OK);
    set_screen_camera(&c);
    screen_to_eye(&c, 10, 10, e);
    screen_to_eye(&c, 50, 30, e + 3);
    screen_to_eye(&c, 90, 50, e + 6);       /* collinear with the first two */
    screen_to_eye(&c, 5.2, 70.1, e + 9);
    screen_to_eye(&c, 90.7, 70.3, e + 12);
    screen_to_eye(&c, 5.3, 70.2, e + 15);   /* sliver */
    m.nv = 6;
    m.nt = 5;
    m.tris = tris;
    (void)count_and_check(&c, &m, e, 0, &mx);
    mbc_render_get_stats(c.r, &st);
    assert_int_equal(st.culled, 3);          /* the three zero-area triangles */
    tr_close(&c);
}

/* Triangles crossing the near plane (and passing behind the eye) and huge
 * triangles reaching far outside the guard band: clipped, not overflowing.
 * The reference is a double-precision ray test against the eye-space
 * triangle in front of the near plane; only pixels within 1/64 pixel of an
 * edge may differ. */
static int ray_hits(const double a[3], const double b[3], const double c[3], double dx, double dy,
                    double dnear, int cull)
{
    /* ray (dx, dy, 1) t from the eye; Moller-Trumbore in double */
    double d[3] = {dx, dy, 1.0}, e1[3], e2[3], pv[3], tv[3], qv[3], det, u, v, t;
    int k;
    for (k = 0; k < 3; k++) {
        e1[k] = b[k] - a[k];
        e2[k] = c[k] - a[k];
        tv[k] = -a[k];
    }
    pv[0] = d[1] * e2[2] - d[2] * e2[1];
    pv[1] = d[2] * e2[0] - d[0] * e2[2];
    pv[2] = d[0] * e2[1] - d[1] * e2[0];
    det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (fabs(det) < 1e-12)
        return 0;
    /* left-handed eye space, y up: a front (CCW seen) face has det < 0 here */
    if (cull && det > 0)
        return 0;
    u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
    qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
    qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
    qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
    v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
    t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
    return u >= 0 && v >= 0 && u + v <= 1 && t >= dnear;
}

static void clip_case(tr_ctx *c, const double tri[3][3], int cull, long *covered)
{
    mbc_render_params p = count_params(cull);
    mbc_render_mesh mesh;
    mbc_render_camera cam = tr_camera(c->w, c->h, 1.0, 100.0, 60.0);
    double hy = tan(30.0 * TR_PI / 180.0), hx = hy * c->w / c->h;
    int32_t e[9];
    uint16_t tris[3] = {0, 1, 2};
    long bad = 0;
    int x, y, k;

    for (k = 0; k < 9; k++)
        e[k] = tr_q16(tri[k / 3][k % 3]);
    memset(&mesh, 0, sizeof(mesh));
    mesh.vertex_count = 3;
    mesh.triangle_count = 1;
    mesh.pos_q16 = e;
    mesh.tris = tris;
    assert_int_equal(mbc_render_set_camera(c->r, &cam), MBC_OK);
    assert_int_equal(mbc_render_begin(c->r, &p), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c->r, &mesh), MBC_OK);
    assert_int_equal(mbc_render_frame(c->r), MBC_OK);
    *covered = 0;
    for (y = 0; y < c->h; y++)
        for (x = 0; x < c->w; x++) {
            double dx = ((x + 0.5) / c->w * 2 - 1) * hx, dy = (1 - (y + 0.5) / c->h * 2) * hy;
            unsigned got = tr_count(c, x, y);
            int want = ray_hits(tri[0], tri[1], tri[2], dx, dy, 1.0, cull);
            assert_true(got <= 1);
            *covered += got;
            if ((int)got != want) {
                /* tolerated only at an edge: the neighbouring sub-pixel rays disagree */
                double s = 1.0 / 64 / c->w * 2 * hx;
                int a1 = ray_hits(tri[0], tri[1], tri[2], dx - s, dy, 1.0, cull);
                int a2 = ray_hits(tri[0], tri[1], tri[2], dx + s, dy, 1.0, cull);
                int a3 = ray_hits(tri[0], tri[1], tri[2], dx, dy - s, 1.0, cull);
                int a4 = ray_hits(tri[0], tri[1], tri[2], dx, dy + s, 1.0, cull);
                if (a1 == a2 && a2 == a3 && a3 == a4)
                    bad++;
            }
        }
    if (bad)
        print_error("%ld pixels away from edges differ from the ray reference\n", bad);
    assert_int_equal(bad, 0);
}

static void test_near_plane_and_huge(void **state)
{
    /* CCW as seen: in eye space (x right, y up, looking +z) counter-clockwise */
    static const double cases[][3][3] = {
        {{-1, -1, 0.5}, {1, -1, 3}, {0, 1, 3}},          /* one corner in front of D = 1 */
        {{-1, -1, 3}, {1, -1, 0.2}, {0, 1, -2}},         /* two corners behind the eye */
        {{-0.3, -0.2, -5}, {0.4, -0.3, 5}, {0.1, 0.6, 5}},/* through the eye plane */
        {{-1e3, -1e3, 50}, {1e3, -1e3, 50}, {0, 1e3, 50}},/* huge: covers the screen */
        {{-3e4, -2e4, 2}, {3e4, -2e4, 2}, {0, 3e4, 90}},  /* huge and slanted */
        {{-2, 0.1, 2}, {30, 0.2, 2}, {-2, 0.3, 2.5}},     /* long sliver across the screen */
    };
    tr_ctx c;
    size_t i;
    long cov;
    (void)state;


    assert_int_equal(tr_open(&c, 64, 48, 48, MBC_PIX_RGB565, 8, 32), MBC_OK);
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        long cov0;
        clip_case(&c, cases[i], 1, &cov);
        clip_case(&c, cases[i], 0, &cov0);
        if (i == 3 || i == 4)
            assert_int_equal(cov, 64 * 48);
        assert_true(cov0 > 0 && cov0 >= cov);
    }
    tr_close(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ties),
        cmocka_unit_test(test_fan),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_random_and_offscreen),
        cmocka_unit_test(test_narrow_triangles),
        cmocka_unit_test(test_closed_meshes),
        cmocka_unit_test(test_near_plane_and_huge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
