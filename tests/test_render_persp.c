/* Perspective-correct texture mapping (src/raster_rows.h) against a
 * double-precision reference: planes seen at grazing angles (long spans,
 * steep w gradients), a close-up wall, random triangles. The texture names its texels, so each pixel tells
 * which texel it sampled; the exact texture coordinate of the pixel centre
 * must lie in that texel up to a tolerance, and the worst excursion is
 * reported. Also the per-pixel reciprocal's bounds. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "test_render_common.h"
#include "support/testutil.h"

#define W 160
#define H 120
#define TW 256
#define TH 128

/* Exact (double) perspective-correct u, v at the centre of pixel (x, y)
 * over the renderer's stored triangles (its own snapped Q8 corners, w and
 * corrected u, v): the front-most triangle covering the centre by the
 * exact rule. Returns 0 when none, or when the centre is within `edge` (in
 * barycentric terms) of an edge. */
static int screen_ref(const mbc_render *r, int x, int y, double edge, double *u, double *v)
{
    double bw = -1, X = x + 0.5, Y = y + 0.5;
    uint32_t t;
    int k, hit = 0;
    for (t = 0; t < r->ntri; t++) {
        double px[3], py[3], w[3], uu[3], vv[3], l[3], area, ww;
        int32_t q[3][2], cu[3], cv[3];
        int idx[3];
        uint32_t ref = r->ref[t];
        if (!r_kept_corners(r, t, idx, cu, cv))
            continue;
        for (k = 0; k < 3; k++) {
            const r_vert *vt = &r->vert[idx[k]];
            px[k] = vt->x_q8 / 256.0;
            py[k] = vt->y_q8 / 256.0;
            w[k] = vt->w_q30 / 1073741824.0;
            q[k][0] = vt->x_q8;
            q[k][1] = vt->y_q8;
        }
        if (ref >= R_REF_POOL) {
            /* a clipped fan: its corners' interpolated uv (seam bit in the outcode byte) */
            for (k = 0; k < 3; k++) {
                const uint16_t *puv = r->puv[(uint32_t)idx[k] - r->max_vertices];
                uu[k] = puv[0] + ((r->vclip[idx[k]] & R_U_HI) ? 65536.0 : 0);
                vv[k] = puv[1];
            }
        } else {
            /* a triangle of the (single) mesh: its uv and flags as the test gave
             * them, the seam and pole corrections applied here */
            const r_mesh *m = &r->mesh[0];
            const uint16_t *tri = m->tris + 3u * ref;
            uint8_t f = m->tri_flags ? m->tri_flags[ref] : 0;
            assert_int_equal(r->nmesh, 1);
            for (k = 0; k < 3; k++) {
                uu[k] = m->uv[2u * tri[k]] + ((f >> k) & 1 ? 65536.0 : 0);
                vv[k] = m->uv[2u * tri[k] + 1];
            }
            if (f & MBC_UV_POLE_MASK) {
                int pk = ((f & MBC_UV_POLE_MASK) >> 3) - 1;
                uu[pk] = floor((uu[(pk + 1) % 3] + uu[(pk + 2) % 3]) / 2);
            }
        }
        for (k = 0; k < 3; k++)   /* the set-up's own corners agree */
            assert_true(uu[k] == cu[k] && vv[k] == cv[k]);
        if (!tr_covers(q[0], q[1], q[2], x, y))
            continue;
        area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
        l[1] = ((X - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (Y - py[0])) / area;
        l[2] = ((px[1] - px[0]) * (Y - py[0]) - (X - px[0]) * (py[1] - py[0])) / area;
        l[0] = 1 - l[1] - l[2];
        ww = l[0] * w[0] + l[1] * w[1] + l[2] * w[2];
        if (ww > bw) {
            bw = ww;
            *u = (l[0] * w[0] * uu[0] + l[1] * w[1] * uu[1] + l[2] * w[2] * uu[2]) / ww / 65536.0;
            *v = (l[0] * w[0] * vv[0] + l[1] * w[1] * vv[1] + l[2] * w[2] * vv[2]) / ww / 65536.0;
            hit = l[0] >= edge && l[1] >= edge && l[2] >= edge;
        }
    }
    return hit;
}

/* Render triangles (eye-space double, uv per corner) and return the worst
 * distance in texels between the exact coordinate and the sampled texel
 * (0 inside it); *judged counts the compared pixels. */
static double worst_excursion(const double *eye, int nv, const uint16_t *tris, int nt,
                              const double *uvc, double d, double fovy, long *judged, int band,
                              double *worst3d)
{
    mbc_render_camera cam = tr_camera(W, H, d, 200.0 > 250 * d ? 250 * d : 200.0, fovy);
    double hy = d * tan(fovy * TR_PI / 360), hx = hy * W / H, worst = 0;
    int32_t *e = malloc((size_t)nv * 3 * sizeof(int32_t));
    uint16_t *uv = malloc((size_t)nv * 2 * sizeof(uint16_t));
    uint8_t *flags = calloc((size_t)nt, 1), *texels = tr_index_texture(TW, TH);
    double *tuv = malloc((size_t)nt * 6 * sizeof(double));
    mbc_texture tex;
    mbc_render_params p;
    mbc_render_mesh mesh;
    tr_ctx c;
    int i, k, x, y;

    /* per-vertex uv in Q0.16 of the texture; u may exceed 1 (repeat): keep
     * the fraction per vertex and carry whole turns in the seam bits */
    for (i = 0; i < 3 * nv; i++)
        e[i] = tr_q16(eye[i]);
    for (i = 0; i < nv; i++) {
        double u = uvc[2 * i] - floor(uvc[2 * i]);
        uv[2 * i] = (uint16_t)((int)floor(u * 65536 + 0.5) & 0xFFFF);
        uv[2 * i + 1] = (uint16_t)floor(uvc[2 * i + 1] * 65536 + 0.5);
    }
    for (i = 0; i < nt; i++) {
        /* a triangle whose u values straddle a whole number gets seam bits,
         * like a spherical map; the reference uses the same values */
        double fl = 1e9;
        for (k = 0; k < 3; k++) {
            double q = uv[2 * tris[3 * i + k]] / 65536.0;
            if (uvc[2 * tris[3 * i + k]] - q < fl) fl = uvc[2 * tris[3 * i + k]] - q;
        }
        for (k = 0; k < 3; k++) {
            int vi = tris[3 * i + k];
            double q = uv[2 * vi] / 65536.0, turns = floor(uvc[2 * vi] - q - fl + 0.5);
            assert_true(turns == 0 || turns == 1);
            if (turns == 1)
                flags[i] |= (uint8_t)MBC_UV_SEAM(k);
            tuv[6 * i + 2 * k] = q + turns;
            tuv[6 * i + 2 * k + 1] = uv[2 * vi + 1] / 65536.0;
        }
    }
    assert_int_equal(tr_open(&c, W, H, band, MBC_PIX_RGB888, nv, 4 * nt), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    assert_int_equal(mbc_texture_init(&tex, texels, TW, TH, MBC_PIX_RGB888), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.texture = &tex;
    p.flags = MBC_RENDER_NO_CULL;
    mesh = tr_textured_mesh(nv, nt, e, uv, tris, flags);
    assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
    assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
    assert_int_equal(mbc_render_frame(c.r), MBC_OK);
    *judged = 0;
    *worst3d = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double u, v, fu, fv, du, dv, u3, v3;
            uint32_t got = tr_px(&c, x, y);
            int gi = (int)(got >> 16), gj = (int)((got >> 8) & 255) / 2;
            if (!screen_ref(c.r, x, y, 0.002, &u, &v))
                continue;
            /* the 3D ray reference, for the record (vertex snapping included) */
            if (tr_ref_uv(eye, tris, nt, tuv, W, H, d, hx, hy, x, y, 0, 0.002, &u3, &v3)) {
                double e3 = fabs(u3 - u) * TW > fabs(v3 - v) * TH ? fabs(u3 - u) * TW : fabs(v3 - v) * TH;
                if (e3 < TW / 2 && e3 > *worst3d)
                    *worst3d = e3;
            }
            fu = u * TW;
            fv = v * TH;
            if (fv < 0.01 || fv > TH - 0.01)
                continue; /* t clamp edge */
            (*judged)++;
            /* distance from fu to the sampled column (mod the width) */
            du = fu - (floor(fu / TW) * TW + gi);
            if (du > TW / 2) du -= TW;
            if (du < -TW / 2) du += TW;
            du = du < 0 ? -du : du > 1 ? du - 1 : 0;
            dv = fv < gj ? gj - fv : fv > gj + 1 ? fv - gj - 1 : 0;
            if (du > worst) worst = du;
            if (dv > worst) worst = dv;
            if ((du > 0.01 || dv > 0.01) && getenv("PERSP_DEBUG"))
                printf("px (%d,%d) exact u %.4f v %.4f got texel %d %d\n", x, y, fu, fv, gi, gj);
        }
    tr_close(&c);
    free(e);
    free(uv);
    free(flags);
    free(texels);
    free(tuv);
    return worst;
}

/* A floor y = -1 from z = 1.05 to 160 as a grid (u advancing 0.7 per
 * column, so whole numbers are crossed inside triangles) and a wall seen at
 * an angle close to the camera. */
#define GX 8
#define GZ 10
static void test_grazing_floor(void **state)
{
    double eye[3 * ((GX + 1) * (GZ + 1) + 4)], uvc[2 * ((GX + 1) * (GZ + 1) + 4)];
    uint16_t tris[3 * (2 * GX * GZ + 2)];
    int i, j, nv = 0, nt = 0;
    long judged;
    double worst, w3;
    (void)state;

    for (j = 0; j <= GZ; j++)
        for (i = 0; i <= GX; i++) {
            eye[3 * nv] = -40.0 + 80.0 * i / GX;
            eye[3 * nv + 1] = -1.0;
            eye[3 * nv + 2] = 1.05 * pow(160 / 1.05, (double)j / GZ);
            uvc[2 * nv] = 0.7 * i;
            uvc[2 * nv + 1] = 0.01 + 0.98 * j / GZ;
            nv++;
        }
    for (j = 0; j < GZ; j++)
        for (i = 0; i < GX; i++) {
            uint16_t a = (uint16_t)(j * (GX + 1) + i), b = (uint16_t)(a + 1);
            uint16_t c = (uint16_t)(a + GX + 1), d = (uint16_t)(c + 1);
            tris[nt++] = a; tris[nt++] = b; tris[nt++] = d;
            tris[nt++] = a; tris[nt++] = d; tris[nt++] = c;
        }
    {
        static const double wall[12] = {-3, -2, 6, -1, -2, 2.5, -1, 3, 2.5, -3, 3, 6};
        static const double wuv[8] = {0.2, 0.98, 0.9, 0.98, 0.9, 0.02, 0.2, 0.02};
        uint16_t w0 = (uint16_t)nv;
        memcpy(eye + 3 * nv, wall, sizeof(wall));
        memcpy(uvc + 2 * nv, wuv, sizeof(wuv));
        nv += 4;
        tris[nt++] = w0; tris[nt++] = (uint16_t)(w0 + 1); tris[nt++] = (uint16_t)(w0 + 2);
        tris[nt++] = w0; tris[nt++] = (uint16_t)(w0 + 2); tris[nt++] = (uint16_t)(w0 + 3);
    }
    worst = worst_excursion(eye, nv, tris, nt / 3, uvc, 1.0, 60.0, &judged, H, &w3);
    print_message("grazing floor: %ld pixels, worst %.5f texel outside the sampled texel "
                  "(vertex snapping adds up to %.3f)\n", judged, worst, w3);
    assert_true(judged > 8000);
    /* the reciprocal's relative error (< 2^-15, render_internal.h) times the
     * texel coordinate: up to 1/128 texel at u = one 256-texel width, 1/64
     * at the seam's second; 0.006 measured here, the bound a regression
     * guard on that */
    assert_true(worst < 0.01);
    assert_true(w3 < 0.5);
    /* the same in bands of 7 lines */
    worst = worst_excursion(eye, nv, tris, nt / 3, uvc, 1.0, 60.0, &judged, 7, &w3);
    assert_true(worst < 0.01);
}

/* Random triangles at random depths and angles. */
static void test_random_triangles(void **state)
{
    int n = tu_under_valgrind() ? 20 : 100, i, k;
    uint32_t seed = 99;
    double worst_all = 0;
    long judged_all = 0;
    (void)state;

    for (i = 0; i < n; i++) {
        double eye[9], uvc[6];
        uint16_t tris[3] = {0, 1, 2};
        long judged;
        double worst, zc, w3;
        seed = seed * 1664525u + 1013904223u;
        zc = 1.5 + (seed >> 8) % 1000 / 100.0;
        for (k = 0; k < 3; k++) {
            seed = seed * 1664525u + 1013904223u;
            eye[3 * k] = ((double)((seed >> 8) % 2001) / 1000.0 - 1.0) * zc * 0.6;
            seed = seed * 1664525u + 1013904223u;
            eye[3 * k + 1] = ((double)((seed >> 8) % 2001) / 1000.0 - 1.0) * zc * 0.45;
            seed = seed * 1664525u + 1013904223u;
            eye[3 * k + 2] = zc + ((double)((seed >> 8) % 2001) / 1000.0 - 1.0) * zc * 0.5;
            seed = seed * 1664525u + 1013904223u;
            uvc[2 * k] = (double)((seed >> 8) % 3001) / 1000.0;
            seed = seed * 1664525u + 1013904223u;
            uvc[2 * k + 1] = 0.02 + (double)((seed >> 8) % 960) / 1000.0;
        }
        /* each triangle's u within 0.9 of its first corner's */
        for (k = 1; k < 3; k++)
            uvc[2 * k] = uvc[0] + fmod(uvc[2 * k], 0.9);
        worst = worst_excursion(eye, 3, tris, 1, uvc, 1.0, 60.0, &judged, H, &w3);
        judged_all += judged;
        if (worst > worst_all)
            worst_all = worst;
    }
    print_message("random triangles: %ld pixels, worst %.5f texel\n", judged_all, worst_all);
    assert_true(judged_all > 20000 / (tu_under_valgrind() ? 5 : 1));
    /* as above: the renderer sees u below 2 widths (a fraction and a seam
     * bit), so at most 1/64 texel plus the planes' rounding; 0.0094 measured */
    assert_true(worst_all < 0.017);
}

/* The two tests below sample a texture of one colour, RGB (200, 100, 50). */
#define ONE_COLOUR 0xC86432u
static uint8_t *one_colour_texture(int texels)
{
    uint8_t *t = malloc((size_t)texels * 3);
    int i;
    for (i = 0; i < texels; i++) {
        t[3 * i] = 200;
        t[3 * i + 1] = 100;
        t[3 * i + 2] = 50;
    }
    return t;
}

/* Pixels drawn in the frame (not the clear colour, 0); each must be the
 * texture's one colour. */
static long drawn_one_colour(const tr_ctx *c)
{
    long drawn = 0;
    int x, y;
    for (y = 0; y < c->h; y++)
        for (x = 0; x < c->w; x++) {
            uint32_t px = tr_px(c, x, y);
            if (px != 0) {
                assert_int_equal(px, ONE_COLOUR);
                drawn++;
            }
        }
    return drawn;
}

/* Triangles seen edge-on, from the near plane to far behind it within a
 * few pixels, with the far plane at its limit (F = 256 D): the steepest w
 * gradients the set-up can meet. Every pixel drawn must be the texture's
 * one colour (the sanitizer builds of this test also catch an overflow or
 * an out-of-texture read: the products of the set-up's Taylor bound, gone
 * since session 7, once overflowed here). */
static void test_edge_on_far_camera(void **state)
{
    const int n = tu_under_valgrind() ? 300 : 3000;
    mbc_render_camera cam = tr_camera(W, H, 1.0, 256.0, 60.0);
    uint8_t *texels = one_colour_texture(TW * TH);
    mbc_texture tex;
    mbc_render_params p;
    mbc_render_mesh mesh;
    int32_t e[9];
    uint16_t uv[6], tris[3] = {0, 1, 2};
    uint32_t seed = 7;
    long drawn = 0;
    tr_ctx c;
    int i, k;
    (void)state;

    assert_int_equal(tr_open(&c, W, H, H, MBC_PIX_RGB888, 3, 4), MBC_OK);
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    assert_int_equal(mbc_texture_init(&tex, texels, TW, TH, MBC_PIX_RGB888), MBC_OK);
    memset(&p, 0, sizeof(p));
    p.texture = &tex;
    p.flags = MBC_RENDER_NO_CULL;
    mesh = tr_textured_mesh(3, 1, e, uv, tris, NULL);
    for (i = 0; i < n; i++) {
        double za, zb, dx, cy;
        seed = seed * 1664525u + 1013904223u;
        za = 1.001 + (seed >> 8) % 1000 / 1000.0;
        seed = seed * 1664525u + 1013904223u;
        zb = 200 + (seed >> 8) % 55;
        seed = seed * 1664525u + 1013904223u;
        dx = (seed >> 8) % 100 / 5000.0;        /* B up to about 2.5 pixels right of A */
        seed = seed * 1664525u + 1013904223u;
        cy = (seed >> 8) % 1000 / 2000.0;       /* C up to 60 pixels below A */
        e[0] = tr_q16(0.01 * za); e[1] = 0; e[2] = tr_q16(za);
        e[3] = tr_q16((0.01 + dx) * zb); e[4] = tr_q16(0.001 * zb); e[5] = tr_q16(zb);
        e[6] = tr_q16(0.01 * za); e[7] = tr_q16(cy * za); e[8] = tr_q16(za);
        for (k = 0; k < 6; k++) {
            seed = seed * 1664525u + 1013904223u;
            uv[k] = (uint16_t)((k & 1) ? 1000 + (seed >> 16) % 63000 : (seed >> 16));
        }
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        drawn += drawn_one_colour(&c);
    }
    print_message("edge-on triangles, far plane 256 D: %d frames, %ld pixels drawn\n", n, drawn);
    assert_true(drawn > 8L * n);                 /* 12.8 a frame measured */
    tr_close(&c);
    free(texels);
}

/* A sliver 0.5 pixel tall whose depth changes by more than the whole range
 * a row (its 32-bit depth gradient wraps; found by a random stress of the
 * renderer's API): the plane's reference value, at the centre of the pixel
 * of its top corner, outside the sliver, once came from the wrapped gradient
 * times a fraction of a pixel, so the depth inside was wrong, and with it w
 * and the texel row: out of the texture. Every drawn pixel must be the
 * texture's one colour, with and without the depth test. */
static void test_sliver_depth_wraps(void **state)
{
    static const int32_t e[9] = { -8670432, 166225, 697288, -244359, 215889, -147507,
                                  -3547520, -34109, 698203 };
    static const uint16_t uv[6] = { 10470, 42715, 46490, 35338, 44434, 59280 };
    static const uint16_t tris[3] = { 2, 1, 0 };
    static const uint8_t flags[1] = { 31 };
    uint8_t *texels = one_colour_texture(128 * 32);
    mbc_render_camera cam;
    mbc_texture tex;
    mbc_render_params p;
    mbc_render_mesh mesh;
    tr_ctx c;
    int pass;
    long drawn = 0;
    (void)state;

    assert_int_equal(tr_open(&c, 238, 7, 7, MBC_PIX_RGB888, 3, 4), MBC_OK);
    assert_int_equal(mbc_render_camera_fovy(&cam, 463252, 27523068, mbc_deg_to_angle(9314789), 238, 7),
                     MBC_OK);  /* D 7.07, F 420, fovy 142.1 degrees */
    assert_int_equal(mbc_render_set_camera(c.r, &cam), MBC_OK);
    assert_int_equal(mbc_texture_init(&tex, texels, 128, 32, MBC_PIX_RGB888), MBC_OK);
    mesh = tr_textured_mesh(3, 1, e, uv, tris, flags);
    for (pass = 0; pass < 2; pass++) {
        memset(&p, 0, sizeof(p));
        p.texture = &tex;
        p.flags = MBC_RENDER_NO_CULL | (pass ? 0u : (uint32_t)MBC_RENDER_NO_DEPTH);
        assert_int_equal(mbc_render_begin(c.r, &p), MBC_OK);
        assert_int_equal(mbc_render_add_mesh(c.r, &mesh), MBC_OK);
        assert_int_equal(mbc_render_frame(c.r), MBC_OK);
        drawn += drawn_one_colour(&c);
    }
    print_message("sliver with a wrapping depth gradient: %ld pixels drawn in two passes\n", drawn);
    assert_true(drawn >= 2);
    tr_close(&c);
    free(texels);
}

/* The per-pixel reciprocal r ~ 2^53 / w over its range: 2^53 (1 - 2^-16) <
 * r w < 2^53 (1 + 2^-15) (tests/test_fixed.c checks its definition). */
static void test_reciprocal(void **state)
{
    uint32_t w;
    (void)state;
    for (w = (1u << 22); w <= (1u << 30); w += 4093u) {
        uint64_t q = r_rcp_q23(w);
        assert_true(q * w > ((uint64_t)1 << 53) - ((uint64_t)1 << 37));
        assert_true(q * w < ((uint64_t)1 << 53) + ((uint64_t)1 << 38));
    }
    assert_int_equal(r_rcp_q23(1u << 30), 131071u << 6);   /* 2^23 (1 - 2^-17) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reciprocal),
        cmocka_unit_test(test_grazing_floor),
        cmocka_unit_test(test_random_triangles),
        cmocka_unit_test(test_edge_on_far_camera),
        cmocka_unit_test(test_sliver_depth_wraps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
