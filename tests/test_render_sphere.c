/* Spherical texture coordinates (SPEC 5, src/texture_sphere.c): the mapping
 * of directions, the seam and pole flags, and rendered frames of a sphere
 * seen from behind (the seam faces the camera) and from above (a pole):
 * every pixel must sample the texel a double-precision reference predicts
 * (texels name themselves), and the same frames without the flags must not. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "test_render_common.h"

#define W 128
#define H 128
#define TW 256
#define TH 128

static int near_u(int a, int b, int tol)
{
    int d = (a - b) & 0xFFFF;
    return d <= tol || d >= 65536 - tol;
}

static void test_directions(void **state)
{
    static const double dirs[][3] = {
        {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 0, -1}, {0, 1, 0}, {0, -1, 0},
        {0, 1, 1}, {1, 0, 1}, {0.3, -0.4, -0.5},
    };
    mbc_q16_t pos[3 * 9], centre[3] = {MBC_Q16(1), MBC_Q16(-2), MBC_Q16(3)};
    uint16_t uv[2 * 9];
    size_t i;
    (void)state;

    for (i = 0; i < 9; i++) {
        pos[3 * i] = centre[0] + tr_q16(2.5 * dirs[i][0]);
        pos[3 * i + 1] = centre[1] + tr_q16(2.5 * dirs[i][1]);
        pos[3 * i + 2] = centre[2] + tr_q16(2.5 * dirs[i][2]);
    }
    assert_int_equal(mbc_sphere_uv(pos, 9, centre, NULL, 0, uv, NULL), MBC_OK);
    for (i = 0; i < 9; i++) {
        const double *d = dirs[i];
        double beta = atan2(d[0], d[2]), gamma = atan2(d[1], sqrt(d[0] * d[0] + d[2] * d[2]));
        int u = (int)floor((beta + TR_PI) / (2 * TR_PI) * 65536 + 0.5);
        int v = (int)floor((TR_PI / 2 - gamma) / TR_PI * 65536 + 0.5);
        if (v > 65535) v = 65535;
        if (fabs(d[1]) < 0.999) /* beta is meaningless at the poles */
            assert_true(near_u(uv[2 * i], u, 3));
        assert_true(abs(uv[2 * i + 1] - v) <= 3);
    }
    /* conventions of the docs: front (+z) u = 1/2, +x u = 3/4, back u = 0,
     * top v = 0 (row 0), bottom v = 65535 */
    assert_true(near_u(uv[0], 32768, 1));
    assert_true(near_u(uv[2], 49152, 1));
    assert_true(near_u(uv[6], 0, 1));
    assert_int_equal(uv[9], 0);
    assert_int_equal(uv[11], 65535);
    /* argument errors */
    assert_int_equal(mbc_sphere_uv(NULL, 9, centre, NULL, 0, uv, NULL), MBC_EINVAL);
    {
        uint16_t bad[3] = {0, 1, 9};
        uint8_t f;
        assert_int_equal(mbc_sphere_uv(pos, 9, centre, bad, 1, uv, &f), MBC_EINDEX);
    }
}

/* Corrected u of triangle t's corners (texture units, seam/pole applied). */
static void corner_u(const uint16_t *uv, const uint16_t *tri, uint8_t f, double u[3])
{
    int k;
    for (k = 0; k < 3; k++)
        u[k] = (uv[2 * tri[k]] + ((f >> k) & 1 ? 65536.0 : 0.0)) / 65536.0;
    if (f & MBC_UV_POLE_MASK) {
        int p = ((f & MBC_UV_POLE_MASK) >> 3) - 1;
        u[p] = (floor(u[(p + 1) % 3] * 65536) + floor(u[(p + 2) % 3] * 65536)) / 2 / 65536.0;
    }
}

static void test_flags(void **state)
{
    tr_mesh m = tr_uv_sphere(12, 24, 1.0, 1.1, 0.9);
    mbc_q16_t *pos = malloc((size_t)m.nv * 3 * sizeof(mbc_q16_t)), centre[3] = {0, 0, 0};
    uint16_t *uv = malloc((size_t)m.nv * 2 * sizeof(uint16_t));
    uint8_t *flags = malloc((size_t)m.nt);
    int i, seams = 0, poles = 0;
    (void)state;

    for (i = 0; i < 3 * m.nv; i++)
        pos[i] = tr_q16(m.p[i]);
    assert_int_equal(mbc_sphere_uv(pos, (uint32_t)m.nv, centre, m.tris, (uint32_t)m.nt, uv, flags),
                     MBC_OK);
    for (i = 0; i < m.nt; i++) {
        double u[3], lo, hi;
        int k, pole = -1;
        corner_u(uv, m.tris + 3 * i, flags[i], u);
        for (k = 0; k < 3; k++)
            if (m.tris[3 * i + k] == 0 || m.tris[3 * i + k] == m.nv - 1)
                pole = k;
        seams += (flags[i] & 7) != 0;
        if (pole >= 0) {
            poles++;
            assert_int_equal((flags[i] & MBC_UV_POLE_MASK) >> 3, pole + 1);
        } else {
            assert_int_equal(flags[i] & MBC_UV_POLE_MASK, 0);
        }
        lo = hi = u[0];
        for (k = 1; k < 3; k++) {
            if (u[k] < lo) lo = u[k];
            if (u[k] > hi) hi = u[k];
        }
        /* every triangle spans one segment of longitude (1/24 turn), never the texture */
        assert_true(hi - lo < 1.5 / 24);
    }
    assert_int_equal(poles, 2 * 24);
    assert_int_equal(seams, 2 * 11); /* the seam column: one quad (2 triangles) per band */
    free(pos);
    free(uv);
    free(flags);
    tr_mesh_free(&m);
}

/* Render the sphere under pose ps with the self-naming texture; count the
 * pixels whose sampled texel differs from the reference (pixels within
 * 0.02 texel of a texel boundary, or near an edge, are not judged). */
static long sphere_mismatches(double yaw, double pitch, int use_flags, int bilinear, long *judged)
{
    tr_mesh m = tr_uv_sphere(16, 32, 1.0, 1.0, 1.0);
    mbc_q16_t *rest = malloc((size_t)m.nv * 3 * sizeof(mbc_q16_t)), centre[3] = {0, 0, 0};
    uint16_t *uv = malloc((size_t)m.nv * 2 * sizeof(uint16_t));
    uint8_t *flags = malloc((size_t)m.nt), *texels = tr_index_texture(TW, TH);
    double *eye = malloc((size_t)m.nv * 3 * sizeof(double)), *tuv = malloc((size_t)m.nt * 6 * sizeof(double));
    tr_pose ps = tr_pose_make(yaw, pitch, 0, 0, 0, 4.0);
    int32_t *e = tr_eye_q16(&m, &ps);
    mbc_render_camera cam = tr_camera(W, H, 2.0, 9.0, 40.0);
    double hy = 2.0 * tan(20.0 * TR_PI / 180), hx = hy, *bbox;
    mbc_texture tex;
    mbc_render_params p;
    mbc_render_mesh mesh;
    tr_ctx c;
    long bad = 0;
    int i, x, y;

    for (i = 0; i < 3 * m.nv; i++)
        rest[i] = tr_q16(m.p[i]);
    for (i = 0; i < m.nv; i++)
        tr_to_eye(&ps, m.p + 3 * i, eye + 3 * i);
    assert_int_equal(mbc_sphere_uv(rest, (uint32_t)m.nv, centre, m.tris, (uint32_t)m.nt, uv, flags),
                     MBC_OK);
    for (i = 0; i < m.nt; i++) {
        double u[3];
        int k;
        corner_u(uv, m.tris + 3 * i, flags[i], u);
        for (k = 0; k < 3; k++) {
            tuv[6 * i + 2 * k] = u[k];
            tuv[6 * i + 2 * k + 1] = uv[2 * m.tris[3 * i + k] + 1] / 65536.0;
        }
    }
    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB888, m.nv, m.nt), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    assert_int_equal(mbc_texture_init(&tex, texels, TW, TH, MBC_PIX_RGB888), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.texture = &tex;
    p.flags = bilinear ? MBC_RENDER_BILINEAR : 0;
    memset(&mesh, 0, sizeof(mesh));
    mesh.vertex_count = (uint32_t)m.nv;
    mesh.triangle_count = (uint32_t)m.nt;
    mesh.pos_q16 = e;
    mesh.uv = uv;
    mesh.tris = m.tris;
    mesh.tri_flags = use_flags ? flags : NULL;
    assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
    assert_int_equal(mbc_render_frame(c.r), MBC_OK);
    *judged = 0;
    bbox = tr_ref_bboxes(eye, m.tris, m.nt); /* all corners are in front (z > 2) */
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double u, v, fu, fv;
            uint32_t got = tr_px(&c, x, y);
            int ti, tj;
            if (!tr_ref_uv_bb(eye, m.tris, m.nt, tuv, bbox, W, H, 2.0, hx, hy, x, y, 1, 0.02, &u, &v))
                continue;
            fu = u * TW;
            fv = v * TH;
            if (fabs(fu - floor(fu + 0.5)) < 0.02 || fabs(fv - floor(fv + 0.5)) < 0.02)
                continue;
            ti = (int)floor(fu) & (TW - 1);
            tj = (int)floor(fv);
            if (tj > TH - 1) tj = TH - 1;
            (*judged)++;
            if (bilinear) {
                /* the blend of the four nearest texels: R stays within them */
                int r = (int)(got >> 16);
                double ru = fu - 0.5, lo = floor(ru);
                int i0 = (int)lo & (TW - 1), i1 = (i0 + 1) & (TW - 1);
                int rmin = i0 < i1 ? i0 : i1, rmax = i0 < i1 ? i1 : i0;
                if (rmax - rmin > 1) { /* wrap between 255 and 0: skip */
                    (*judged)--;
                    continue;
                }
                if (r < rmin || r > rmax)
                    bad++;
            } else if ((int)(got >> 16) != ti || (int)((got >> 8) & 255) != 2 * tj) {
                bad++;
            }
        }
    tr_close(&c);
    free(bbox);
    free(rest);
    free(uv);
    free(flags);
    free(texels);
    free(eye);
    free(tuv);
    free(e);
    tr_mesh_free(&m);
    return bad;
}

static void test_seam_from_behind(void **state)
{
    long judged, bad;
    (void)state;
    /* yaw 180: the back of the sphere (beta = +-pi, the seam) faces the camera */
    bad = sphere_mismatches(180, 0, 1, 0, &judged);
    assert_true(judged > 4000);
    assert_int_equal(bad, 0);
    bad = sphere_mismatches(170, 10, 1, 1, &judged);
    assert_true(judged > 4000);
    assert_int_equal(bad, 0);
    /* without the seam flags the seam column smears across the texture */
    bad = sphere_mismatches(180, 0, 0, 0, &judged);
    assert_true(bad > 100);
}

static void test_pole_from_above(void **state)
{
    long judged, bad;
    (void)state;
    /* pitch 90: the north pole faces the camera, all the pole fan visible */
    bad = sphere_mismatches(30, 90, 1, 0, &judged);
    assert_true(judged > 4000);
    assert_int_equal(bad, 0);
    bad = sphere_mismatches(-20, -80, 1, 0, &judged); /* the south pole */
    assert_true(judged > 4000);
    assert_int_equal(bad, 0);
    /* without the pole flags the fan's pole corner takes one arbitrary u */
    bad = sphere_mismatches(30, 90, 0, 0, &judged);
    assert_true(bad > 100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_directions),
        cmocka_unit_test(test_flags),
        cmocka_unit_test(test_seam_from_behind),
        cmocka_unit_test(test_pole_from_above),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
