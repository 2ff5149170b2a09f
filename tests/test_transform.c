/* Transformation engine (include/mbc/transform.h, SPEC 2 and 6.1) against
 * the double reference of tests/support/anim_ref.c: elementary matrices,
 * products, saturation, the modelling matrix T Rz Rx Ry S, the viewing
 * matrix with its z flip, eq 3.4 into pixels, and random poses of a head at
 * about 6 units in front of a 30-degree camera at 320x240.
 *
 * Tolerances (docs/animation.md, "Tolerances"; LSB = 2^-16):
 *   elementary rotation entries          <= 1 LSB   (Q1.30 sin/cos rounded to Q16)
 *   pose matrix entries                  <= 4 LSB * max(1, scale)
 *   camera matrix entries                <= 2 LSB * (1 + |eye|)
 *   model -> world (M p), |p| <= 1.5     <= 8 LSB
 *   screen x, y                          <= 1/16 pixel
 *   screen z16                           <= 8 (of 0..65535); eq 3.4 alone <= 1
 *   window half-size h_y, h_x            <= 2 LSB */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "mbc/error.h"
#include "mbc/fixed.h"
#include "mbc/transform.h"
#include "support/anim_ref.h"
#include "support/testutil.h"

#define LSB (1.0 / 65536.0)
#define TOL_ROT_LSB 1.0
#define TOL_POSE_LSB 4.0
#define TOL_CAM_LSB 2.0
#define TOL_WORLD_LSB 8.0
#define TOL_SCREEN_PX (1.0 / 16.0)
#define TOL_Z16 8.0

static uint32_t rng = 0x2545F491u;
static uint32_t rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}
/* Uniform integer in [lo, hi]. */
static int32_t rnd_range(int32_t lo, int32_t hi)
{
    return lo + (int32_t)(rnd() % (uint32_t)(hi - lo + 1));
}

static double mat_err(const mbc_mat4 *a, const ar_mat4 *r, int rows, int cols)
{
    double e = 0.0;
    int i, j;
    for (i = 0; i < rows; i++)
        for (j = 0; j < cols; j++) {
            double d = fabs(ar_q16(a->m[i][j]) - r->m[i][j]);
            e = d > e ? d : e;
        }
    return e;
}

/* ---- Elementary matrices -------------------------------------------------- */
static void test_elementary(void **state)
{
    mbc_mat4 m, a, b, c;
    mbc_q16_t p[3] = { MBC_Q16(1), MBC_Q16(2), MBC_Q16(3) }, q[3];
    int i, j;
    (void)state;
    mbc_mat4_identity(&m);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            assert_int_equal(m.m[i][j], i == j ? MBC_Q16_ONE : 0);
    /* quarter turns are exact: x -> y about z, y -> z about x, z -> x about y */
    mbc_mat4_rot_z(&m, MBC_ANGLE_QUARTER);
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], -MBC_Q16(2));
    assert_int_equal(q[1], MBC_Q16(1));
    assert_int_equal(q[2], MBC_Q16(3));
    mbc_mat4_rot_x(&m, MBC_ANGLE_QUARTER);
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], MBC_Q16(1));
    assert_int_equal(q[1], -MBC_Q16(3));
    assert_int_equal(q[2], MBC_Q16(2));
    mbc_mat4_rot_y(&m, MBC_ANGLE_QUARTER);
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], MBC_Q16(3));
    assert_int_equal(q[1], MBC_Q16(2));
    assert_int_equal(q[2], -MBC_Q16(1));
    /* translation moves points, not directions; scale */
    mbc_mat4_translate(&m, MBC_Q16(10), -MBC_Q16(20), MBC_Q16_HALF);
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], MBC_Q16(11));
    assert_int_equal(q[1], -MBC_Q16(18));
    assert_int_equal(q[2], MBC_Q16(3) + MBC_Q16_HALF);
    mbc_mat4_apply_dir(&m, p, q);
    assert_memory_equal(q, p, sizeof q);
    mbc_mat4_scale(&m, MBC_Q16(2), MBC_Q16_HALF, -MBC_Q16(1));
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], MBC_Q16(2));
    assert_int_equal(q[1], MBC_Q16(1));
    assert_int_equal(q[2], -MBC_Q16(3));
    /* in-place application */
    memcpy(q, p, sizeof q);
    mbc_mat4_apply(&m, q, q);
    assert_int_equal(q[2], -MBC_Q16(3));

    /* products: out may alias either input */
    mbc_mat4_rot_x(&a, 1234);
    mbc_mat4_rot_y(&b, -5678);
    mbc_mat4_mul(&a, &b, &c);
    m = a;
    mbc_mat4_mul(&m, &b, &m);
    assert_memory_equal(&m, &c, sizeof m);
    m = b;
    mbc_mat4_mul(&a, &m, &m);
    assert_memory_equal(&m, &c, sizeof m);
    /* a rotation times its inverse is the identity within rounding */
    mbc_mat4_rot_z(&a, 7777);
    mbc_mat4_rot_z(&b, -7777);
    mbc_mat4_mul(&a, &b, &c);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            assert_true(abs(c.m[i][j] - (i == j ? MBC_Q16_ONE : 0)) <= 2);
}

static void test_rotations_vs_ref(void **state)
{
    double worst = 0.0;
    int k, axis;
    (void)state;
    for (k = 0; k < 20000; k++) {
        mbc_angle_t a = k < 4 ? k * MBC_ANGLE_QUARTER : rnd_range(-2 * MBC_ANGLE_TURN, 2 * MBC_ANGLE_TURN);
        for (axis = 0; axis < 3; axis++) {
            mbc_mat4 m;
            ar_mat4 r;
            double e;
            if (axis == 0) {
                mbc_mat4_rot_x(&m, a);
                ar_rot_x(&r, ar_angle_rad(a));
            } else if (axis == 1) {
                mbc_mat4_rot_y(&m, a);
                ar_rot_y(&r, ar_angle_rad(a));
            } else {
                mbc_mat4_rot_z(&m, a);
                ar_rot_z(&r, ar_angle_rad(a));
            }
            e = mat_err(&m, &r, 4, 4) / LSB;
            worst = e > worst ? e : worst;
        }
    }
    printf("# rotation matrix entries: max error %.3f LSB (bound %.1f)\n", worst, TOL_ROT_LSB);
    assert_true(worst <= TOL_ROT_LSB);
}

/* ---- Saturation ---------------------------------------------------------- */
static void test_saturation(void **state)
{
    mbc_mat4 m, big;
    mbc_q16_t p[3] = { 1 << 30, -(1 << 30), 5 }, q[3];
    (void)state;
    mbc_mat4_scale(&m, MBC_Q16(4), MBC_Q16(4), MBC_Q16(4));
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], INT32_MAX);
    assert_int_equal(q[1], INT32_MIN);
    assert_int_equal(q[2], 20);
    mbc_mat4_scale(&big, MBC_Q16(256), MBC_Q16(-256), MBC_Q16(1));
    mbc_mat4_mul(&big, &big, &m); /* 65536 and 65536: 2^32 in Q16 saturates */
    assert_int_equal(m.m[0][0], INT32_MAX);
    assert_int_equal(m.m[1][1], INT32_MAX);
    assert_int_equal(m.m[2][2], MBC_Q16_ONE);
    mbc_mat4_translate(&m, INT32_MAX, INT32_MIN, 0);
    p[0] = p[1] = MBC_Q16(1000);
    mbc_mat4_apply(&m, p, q);
    assert_int_equal(q[0], INT32_MAX);
    assert_int_equal(q[1], INT32_MIN + MBC_Q16(1000));
}

/* ---- Pose and camera matrices ------------------------------------------- */
static void random_pose(mbc_pose *p)
{
    p->rot[0] = rnd_range(MBC_ANGLE_DEG(-45, 1), MBC_ANGLE_DEG(45, 1));
    p->rot[1] = rnd_range(MBC_ANGLE_DEG(-60, 1), MBC_ANGLE_DEG(60, 1));
    p->rot[2] = rnd_range(MBC_ANGLE_DEG(-30, 1), MBC_ANGLE_DEG(30, 1));
    p->translate_q16[0] = rnd_range(-MBC_Q16_FRAC(3, 10), MBC_Q16_FRAC(3, 10));
    p->translate_q16[1] = rnd_range(-MBC_Q16_FRAC(3, 10), MBC_Q16_FRAC(3, 10));
    p->translate_q16[2] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    p->scale_q16 = rnd_range(MBC_Q16_FRAC(8, 10), MBC_Q16_FRAC(12, 10));
}

static void random_camera(mbc_camera *c)
{
    c->eye_q16[0] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->eye_q16[1] = rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->eye_q16[2] = MBC_Q16(6) + rnd_range(-MBC_Q16_FRAC(2, 10), MBC_Q16_FRAC(2, 10));
    c->yaw = rnd_range(MBC_ANGLE_DEG(-3, 1), MBC_ANGLE_DEG(3, 1));
    c->pitch = rnd_range(MBC_ANGLE_DEG(-3, 1), MBC_ANGLE_DEG(3, 1));
}

static void test_pose_matrix(void **state)
{
    double worst = 0.0, worst_t = 0.0;
    int k;
    mbc_pose id;
    mbc_mat4 m;
    (void)state;
    mbc_pose_identity(&id);
    assert_int_equal(id.rot[0] | id.rot[1] | id.rot[2], 0);
    assert_int_equal(id.translate_q16[0] | id.translate_q16[1] | id.translate_q16[2], 0);
    assert_int_equal(id.scale_q16, MBC_Q16_ONE);
    mbc_pose_matrix(&id, &m);
    {
        mbc_mat4 e;
        mbc_mat4_identity(&e);
        assert_memory_equal(&m, &e, sizeof m);
    }
    for (k = 0; k < 20000; k++) {
        mbc_pose p;
        ar_mat4 r;
        double e, s;
        random_pose(&p);
        if (k % 4 == 0) { /* wider: any angle, scale up to 4 */
            p.rot[0] = rnd_range(-MBC_ANGLE_HALF, MBC_ANGLE_HALF);
            p.rot[1] = rnd_range(-MBC_ANGLE_HALF, MBC_ANGLE_HALF);
            p.rot[2] = rnd_range(-MBC_ANGLE_HALF, MBC_ANGLE_HALF);
            p.scale_q16 = rnd_range(MBC_Q16_FRAC(1, 4), MBC_Q16(4));
            p.translate_q16[0] = rnd_range(-MBC_Q16(100), MBC_Q16(100));
        }
        mbc_pose_matrix(&p, &m);
        ar_pose_matrix(&p, &r);
        s = ar_q16(p.scale_q16);
        e = mat_err(&m, &r, 3, 3) / LSB / (s > 1.0 ? s : 1.0);
        worst = e > worst ? e : worst;
        e = 0.0;
        {
            int i;
            for (i = 0; i < 3; i++)
                e = fmax(e, fabs(ar_q16(m.m[i][3]) - r.m[i][3]) / LSB);
            for (i = 0; i < 4; i++)
                assert_int_equal(m.m[3][i], i == 3 ? MBC_Q16_ONE : 0);
        }
        worst_t = e > worst_t ? e : worst_t;
    }
    printf("# pose matrix: rotation-scale entries max error %.3f LSB per unit of scale, translation %.3f LSB (bound %.1f)\n",
           worst, worst_t, TOL_POSE_LSB);
    assert_true(worst <= TOL_POSE_LSB);
    assert_true(worst_t <= TOL_POSE_LSB);
}

/* T Rz Rx Ry S composed explicitly from the public primitives: what
 * mbc_pose_matrix and mbc_pose_matrices must give bit for bit, including the
 * rotations by 0 they skip (R(0) = I and I m = m exactly). */
static void pose_by_products(const mbc_pose *p, mbc_mat4 *m)
{
    mbc_mat4 t;
    int i;
    mbc_mat4_scale(m, p->scale_q16, p->scale_q16, p->scale_q16);
    mbc_mat4_rot_y(&t, p->rot[1]);
    mbc_mat4_mul(&t, m, m);
    mbc_mat4_rot_x(&t, p->rot[0]);
    mbc_mat4_mul(&t, m, m);
    mbc_mat4_rot_z(&t, p->rot[2]);
    mbc_mat4_mul(&t, m, m);
    for (i = 0; i < 3; i++)
        m->m[i][3] = mbc_add_sat32(m->m[i][3], p->translate_q16[i]);
}

static void test_pose_matrices(void **state)
{
    int k;
    (void)state;
    for (k = 0; k < 4000; k++) {
        mbc_pose p, r;
        mbc_mat4 want, want_rot, m, m2, rot;
        random_pose(&p);
        if (k & 1)
            p.rot[k % 3] = 0;               /* the skipped identities */
        if (k % 5 == 0)
            p.rot[0] = p.rot[1] = p.rot[2] = 0;
        if (k % 7 == 0)
            p.scale_q16 = rnd_range(MBC_Q16_FRAC(1, 4), MBC_Q16(4));
        pose_by_products(&p, &want);
        r = p;
        r.scale_q16 = MBC_Q16_ONE;
        r.translate_q16[0] = r.translate_q16[1] = r.translate_q16[2] = 0;
        pose_by_products(&r, &want_rot);
        mbc_pose_matrix(&p, &m);
        mbc_pose_matrices(&p, &m2, &rot);
        assert_memory_equal(&m, &want, sizeof m);
        assert_memory_equal(&m2, &want, sizeof m2);
        assert_memory_equal(&rot, &want_rot, sizeof rot);
    }
}

static void test_camera_matrix(void **state)
{
    mbc_camera c;
    mbc_mat4 v;
    mbc_q16_t o[3] = { 0, 0, 0 }, e[3], px[3] = { MBC_Q16(1), MBC_Q16(2), 0 };
    double worst = 0.0;
    int k;
    (void)state;
    /* on +z looking at the origin: it is 6 ahead (+z_E), +x stays right, +y up */
    memset(&c, 0, sizeof c);
    c.eye_q16[2] = MBC_Q16(6);
    mbc_camera_matrix(&c, &v);
    mbc_mat4_apply(&v, o, e);
    assert_int_equal(e[0], 0);
    assert_int_equal(e[1], 0);
    assert_int_equal(e[2], MBC_Q16(6));
    mbc_mat4_apply(&v, px, e);
    assert_int_equal(e[0], MBC_Q16(1));
    assert_int_equal(e[1], MBC_Q16(2));
    assert_int_equal(e[2], MBC_Q16(6));
    /* yaw +90 degrees on +x looks along world -x, at the origin */
    c.eye_q16[0] = MBC_Q16(6);
    c.eye_q16[2] = 0;
    c.yaw = MBC_ANGLE_QUARTER;
    mbc_camera_matrix(&c, &v);
    mbc_mat4_apply(&v, o, e);
    assert_true(abs(e[0]) <= 1 && abs(e[1]) <= 1 && abs(e[2] - MBC_Q16(6)) <= 1);
    /* ... and world -z is then to its right */
    {
        mbc_q16_t mz[3] = { MBC_Q16(6), 0, -MBC_Q16(1) };
        mbc_mat4_apply(&v, mz, e);
        assert_true(abs(e[0] - MBC_Q16(1)) <= 1 && abs(e[2]) <= 1);
    }
    /* pitch -90 degrees above the origin looks down at it */
    c.eye_q16[0] = 0;
    c.eye_q16[1] = MBC_Q16(6);
    c.yaw = 0;
    c.pitch = -MBC_ANGLE_QUARTER;
    mbc_camera_matrix(&c, &v);
    mbc_mat4_apply(&v, o, e);
    assert_true(abs(e[0]) <= 1 && abs(e[1]) <= 1 && abs(e[2] - MBC_Q16(6)) <= 1);

    for (k = 0; k < 20000; k++) {
        ar_mat4 r;
        double err, len;
        c.eye_q16[0] = rnd_range(-MBC_Q16(8), MBC_Q16(8));
        c.eye_q16[1] = rnd_range(-MBC_Q16(8), MBC_Q16(8));
        c.eye_q16[2] = rnd_range(-MBC_Q16(8), MBC_Q16(8));
        c.yaw = rnd_range(-MBC_ANGLE_HALF, MBC_ANGLE_HALF);
        c.pitch = rnd_range(-MBC_ANGLE_QUARTER, MBC_ANGLE_QUARTER);
        mbc_camera_matrix(&c, &v);
        ar_camera_matrix(&c, &r);
        len = sqrt(ar_q16(c.eye_q16[0]) * ar_q16(c.eye_q16[0]) + ar_q16(c.eye_q16[1]) * ar_q16(c.eye_q16[1]) +
                   ar_q16(c.eye_q16[2]) * ar_q16(c.eye_q16[2]));
        err = mat_err(&v, &r, 4, 4) / LSB / (1.0 + len);
        worst = err > worst ? err : worst;
    }
    printf("# camera matrix: max error %.3f LSB per (1 + |eye|) (bound %.1f)\n", worst, TOL_CAM_LSB);
    assert_true(worst <= TOL_CAM_LSB);
}

/* ---- Perspective (eq 3.4) ------------------------------------------------- */
static void test_persp(void **state)
{
    mbc_persp p;
    ar_persp r;
    mbc_q16_t x, y, eye[3];
    uint16_t z;
    (void)state;
    /* argument checks */
    assert_int_equal(mbc_persp_init(&p, 0, MBC_Q16(9), MBC_Q16(1), MBC_Q16(1), 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(4), MBC_Q16(1), MBC_Q16(1), 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(3), MBC_Q16(1), MBC_Q16(1), 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(9), 0, MBC_Q16(1), 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(9), MBC_Q16(1), -1, 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(9), MBC_Q16(1), MBC_Q16(1), 0, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(9), MBC_Q16(1), MBC_Q16(1), 320, 4097), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(NULL, MBC_Q16(4), MBC_Q16(9), MBC_Q16(1), MBC_Q16(1), 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init(&p, MBC_Q16(4), MBC_Q16(9), MBC_Q16(1), MBC_Q16(1), 4096, 1), MBC_OK);
    assert_int_equal(mbc_persp_init_fovy(&p, MBC_Q16(4), MBC_Q16(9), 0, 320, 240), MBC_EINVAL);
    assert_int_equal(mbc_persp_init_fovy(&p, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), 0, 240), MBC_EINVAL);

    /* the bench camera: fovy 30, near 4, far 9, 320x240 */
    assert_int_equal(mbc_persp_init_fovy(&p, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), 320, 240), MBC_OK);
    ar_persp_init_fovy(&r, 4.0, 9.0, MBC_ANGLE_DEG(30, 1), 320, 240);
    printf("# fovy 30: h_y %.7f (ref %.7f), h_x %.7f (ref %.7f), kx %.5f (ref %.5f)\n", ar_q16(p.hy_q16), r.hy,
           ar_q16(p.hx_q16), r.hx, ar_q16(p.kx_q16), r.d * 320 / (2 * r.hx));
    assert_true(fabs(ar_q16(p.hy_q16) - r.hy) <= 2 * LSB);
    assert_true(fabs(ar_q16(p.hx_q16) - r.hx) <= 2 * LSB);
    /* kx, ky inherit the relative error of h (2 LSB of 1.07..1.43: < 3e-5) */
    assert_true(fabs(ar_q16(p.kx_q16) / (r.d * 320 / (2 * r.hx)) - 1.0) <= 3e-5);
    assert_true(fabs(ar_q16(p.ky_q16) / (r.d * 240 / (2 * r.hy)) - 1.0) <= 3e-5);

    /* nearer than D: refused; at D depth 0, at F depth 65535, centre at w/2, h/2 */
    eye[0] = eye[1] = 0;
    eye[2] = MBC_Q16(4) - 1;
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_EVALUE);
    eye[2] = MBC_Q16(4);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_int_equal(z, 0);
    assert_int_equal(x, MBC_Q16(160));
    assert_int_equal(y, MBC_Q16(120));
    eye[2] = MBC_Q16(9);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_int_equal(z, 65535);
    /* z_E = 6: z_S = 9 (1 - 4/6) / 5 = 0.6, z16 = 0.6 * 65535 = 39321 */
    eye[2] = MBC_Q16(6);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    printf("# z_E = 6 (D 4, F 9): z16 %u (exact 39321)\n", (unsigned)z);
    assert_true(abs((int)z - 39321) <= 1);
    eye[2] = MBC_Q16(100);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_int_equal(z, 65535);
    /* the window's corners: x_E = h_x z_E / D maps to x = width, y_E = h_y z_E / D to y = 0 */
    eye[2] = MBC_Q16(6);
    eye[0] = (mbc_q16_t)lround(r.hx * 6.0 / 4.0 * 65536.0);
    eye[1] = (mbc_q16_t)lround(r.hy * 6.0 / 4.0 * 65536.0);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_true(fabs(ar_q16(x) - 320.0) <= TOL_SCREEN_PX);
    assert_true(fabs(ar_q16(y) - 0.0) <= TOL_SCREEN_PX);
    eye[0] = -eye[0];
    eye[1] = -eye[1];
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_true(fabs(ar_q16(x) - 0.0) <= TOL_SCREEN_PX);
    assert_true(fabs(ar_q16(y) - 240.0) <= TOL_SCREEN_PX);
    /* far outside the window: saturates, no overflow */
    eye[0] = INT32_MAX;
    eye[1] = INT32_MIN;
    eye[2] = MBC_Q16(4);
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_int_equal(x, INT32_MAX);
    assert_int_equal(y, INT32_MAX);
    eye[2] = INT32_MAX;
    assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
    assert_int_equal(z, 65535);

    /* random eye-space points in the frustum, several windows */
    {
        double wx = 0.0, wz = 0.0;
        int k;
        for (k = 0; k < 50000; k++) {
            double sx, sy, sz, ze;
            int w = 1 + (int)(rnd() % 640), h = 1 + (int)(rnd() % 480);
            mbc_angle_t fovy = rnd_range(MBC_ANGLE_DEG(10, 1), MBC_ANGLE_DEG(90, 1));
            double e3[3];
            assert_int_equal(mbc_persp_init_fovy(&p, MBC_Q16(4), MBC_Q16(9), fovy, w, h), MBC_OK);
            ar_persp_init_fovy(&r, 4.0, 9.0, fovy, w, h);
            eye[2] = rnd_range(MBC_Q16(4), MBC_Q16(9));
            ze = ar_q16(eye[2]);
            eye[0] = (mbc_q16_t)((double)rnd_range(-65536, 65536) / 65536.0 * r.hx * ze / 4.0 * 65536.0);
            eye[1] = (mbc_q16_t)((double)rnd_range(-65536, 65536) / 65536.0 * r.hy * ze / 4.0 * 65536.0);
            assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
            e3[0] = ar_q16(eye[0]);
            e3[1] = ar_q16(eye[1]);
            e3[2] = ze;
            assert_int_equal(ar_project(&r, e3, &sx, &sy, &sz), 0);
            wx = fmax(wx, fmax(fabs(ar_q16(x) - sx), fabs(ar_q16(y) - sy)));
            wz = fmax(wz, fabs((double)z - sz));
        }
        printf("# eq 3.4 alone (exact eye points, 1..640 x 1..480, fovy 10..90): max |dx|,|dy| %.5f px, |dz16| %.3f\n",
               wx, wz);
        assert_true(wx <= TOL_SCREEN_PX);
        assert_true(wz <= 1.0); /* exact eye points: the rounding of z16 and of F / (F - D) */
    }
}

/* ---- The whole chain: random poses of a head-sized point cloud ---------- */
static void test_random_poses_screen(void **state)
{
    mbc_persp p;
    ar_persp r;
    double wxy = 0.0, wz = 0.0, ww = 0.0;
    int k, v, n = tu_under_valgrind() ? 300 : 3000;
    (void)state;
    assert_int_equal(mbc_persp_init_fovy(&p, MBC_Q16(4), MBC_Q16(9), MBC_ANGLE_DEG(30, 1), 320, 240), MBC_OK);
    ar_persp_init_fovy(&r, 4.0, 9.0, MBC_ANGLE_DEG(30, 1), 320, 240);
    for (k = 0; k < n; k++) {
        mbc_pose pose;
        mbc_camera cam;
        mbc_mat4 m, vw, vm;
        ar_mat4 rm, rv, rvm;
        random_pose(&pose);
        random_camera(&cam);
        mbc_pose_matrix(&pose, &m);
        mbc_camera_matrix(&cam, &vw);
        mbc_mat4_mul(&vw, &m, &vm);
        ar_pose_matrix(&pose, &rm);
        ar_camera_matrix(&cam, &rv);
        ar_mul(&rv, &rm, &rvm);
        for (v = 0; v < 100; v++) {
            mbc_q16_t pt[3], w[3], eye[3], x, y;
            uint16_t z;
            double d[3], rw[3], scr[3], len;
            int j;
            do { /* a point in the unit ball (a head of 2 units) */
                for (j = 0; j < 3; j++)
                    pt[j] = rnd_range(-65536, 65536);
                len = sqrt(ar_q16(pt[0]) * ar_q16(pt[0]) + ar_q16(pt[1]) * ar_q16(pt[1]) +
                           ar_q16(pt[2]) * ar_q16(pt[2]));
            } while (len > 1.0);
            for (j = 0; j < 3; j++)
                d[j] = ar_q16(pt[j]);
            mbc_mat4_apply(&m, pt, w);
            ar_apply(&rm, d, rw);
            for (j = 0; j < 3; j++)
                ww = fmax(ww, fabs(ar_q16(w[j]) - rw[j]) / LSB);
            mbc_mat4_apply(&vm, pt, eye);
            assert_int_equal(mbc_project(&p, eye, &x, &y, &z), MBC_OK);
            assert_int_equal(ar_screen(&rvm, &r, d, scr), 0);
            wxy = fmax(wxy, fmax(fabs(ar_q16(x) - scr[0]), fabs(ar_q16(y) - scr[1])));
            wz = fmax(wz, fabs((double)z - scr[2]));
        }
    }
    printf("# %d random poses x 100 points: world max error %.2f LSB (bound %.0f), screen max |dx|,|dy| %.5f px "
           "(bound %.4f), |dz16| %.3f (bound %.0f)\n",
           n, ww, TOL_WORLD_LSB, wxy, TOL_SCREEN_PX, wz, TOL_Z16);
    assert_true(ww <= TOL_WORLD_LSB);
    assert_true(wxy <= TOL_SCREEN_PX);
    assert_true(wz <= TOL_Z16);
}

/* ---- The benchmark's poses: T(0,0,-6.2) Rz Rx Ry in GL eye space --------- */
static void test_bench_poses(void **state)
{
    char path[512];
    FILE *f;
    char line[1024];
    int count = 0;
    double worst = 0.0;
    (void)state;
    f = fopen(tu_shared_path("bench/scene/poses.txt", path, sizeof path) ? path : "", "r");
    if (!f) {
        printf("# ../shared/bench/scene/poses.txt absent: skipped\n");
        skip();
        return;
    }
    while (fgets(line, sizeof line, f)) {
        int idx;
        double yaw, pitch, roll, g[16];
        mbc_pose pose;
        mbc_mat4 m;
        int i, j;
        if (line[0] == '#')
            continue;
        if (sscanf(line, "%d %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &idx, &yaw,
                   &pitch, &roll, &g[0], &g[1], &g[2], &g[3], &g[4], &g[5], &g[6], &g[7], &g[8], &g[9], &g[10], &g[11],
                   &g[12], &g[13], &g[14], &g[15]) != 20)
            continue;
        mbc_pose_identity(&pose);
        pose.rot[0] = (mbc_angle_t)lround(pitch * 65536.0 / 360.0);
        pose.rot[1] = (mbc_angle_t)lround(yaw * 65536.0 / 360.0);
        pose.rot[2] = (mbc_angle_t)lround(roll * 65536.0 / 360.0);
        pose.translate_q16[2] = (mbc_q16_t)lround(-6.2 * 65536.0);
        mbc_pose_matrix(&pose, &m);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 4; j++)
                worst = fmax(worst, fabs(ar_q16(m.m[i][j]) - g[4 * j + i])); /* GL: column-major */
        count++;
    }
    fclose(f);
    /* Binary angles are within 0.5 unit (4.8e-5 rad) of the file's degrees,
     * three of them, plus 4 LSB of the matrix and the file's 7 decimals:
     * 2.5e-4. A wrong order or sign of the rotations gives errors > 0.01. */
    printf("# %d bench poses: max |M - modelview| %.2e (bound 2.5e-4)\n", count, worst);
    assert_true(count == 60);
    assert_true(worst <= 2.5e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elementary),
        cmocka_unit_test(test_rotations_vs_ref),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_pose_matrix),
        cmocka_unit_test(test_pose_matrices),
        cmocka_unit_test(test_camera_matrix),
        cmocka_unit_test(test_persp),
        cmocka_unit_test(test_random_poses_screen),
        cmocka_unit_test(test_bench_poses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
