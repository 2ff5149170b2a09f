/* Transformation engine: 4x4 fixed-point matrices (SPEC 2), the modelling
 * transform of the global motion, the viewing transform and eq 3.4. */
#include <stddef.h>

#include "mbc/transform.h"
#include "mbc/error.h"
#include "transform_apply.h"

void mbc_mat4_identity(mbc_mat4 *m)
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            m->m[i][j] = i == j ? MBC_Q16_ONE : 0;
}

void mbc_mat4_mul(const mbc_mat4 *a, const mbc_mat4 *b, mbc_mat4 *out)
{
    mbc_mat4 r;
    int i, j, k;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            int64_t acc = 0;
            for (k = 0; k < 4; k++)
                acc += (int64_t)a->m[i][k] * b->m[k][j];
            r.m[i][j] = mbc_sat32(mbc_shr_round64(acc, 16));
        }
    *out = r;
}

void mbc_mat4_translate(mbc_mat4 *m, mbc_q16_t x, mbc_q16_t y, mbc_q16_t z)
{
    mbc_mat4_identity(m);
    m->m[0][3] = x;
    m->m[1][3] = y;
    m->m[2][3] = z;
}

void mbc_mat4_scale(mbc_mat4 *m, mbc_q16_t sx, mbc_q16_t sy, mbc_q16_t sz)
{
    mbc_mat4_identity(m);
    m->m[0][0] = sx;
    m->m[1][1] = sy;
    m->m[2][2] = sz;
}

/* Rotation entries from Q1.30 sin/cos rounded to Q16.16. */
static void rot(mbc_mat4 *m, mbc_angle_t a, int i, int j)
{
    mbc_q16_t c = mbc_q30_to_q16(mbc_cos_q30(a)), s = mbc_q30_to_q16(mbc_sin_q30(a));
    mbc_mat4_identity(m);
    m->m[i][i] = c;
    m->m[i][j] = -s;
    m->m[j][i] = s;
    m->m[j][j] = c;
}

void mbc_mat4_rot_x(mbc_mat4 *m, mbc_angle_t a) { rot(m, a, 1, 2); }
void mbc_mat4_rot_y(mbc_mat4 *m, mbc_angle_t a) { rot(m, a, 2, 0); }
void mbc_mat4_rot_z(mbc_mat4 *m, mbc_angle_t a) { rot(m, a, 0, 1); }

void mbc_mat4_apply(const mbc_mat4 *m, const mbc_q16_t p[3], mbc_q16_t out[3]) { mbc_apply(m, p, out, 1); }
void mbc_mat4_apply_dir(const mbc_mat4 *m, const mbc_q16_t d[3], mbc_q16_t out[3]) { mbc_apply(m, d, out, 0); }

void mbc_pose_identity(mbc_pose *p)
{
    int i;
    for (i = 0; i < 3; i++) {
        p->rot[i] = 0;
        p->translate_q16[i] = 0;
    }
    p->scale_q16 = MBC_Q16_ONE;
}

/* m = R(a) m for the rotation rotf, and rot = R(a) rot too unless rot is
 * NULL; none for a = 0, where R is the identity and the product the matrix
 * itself (65536 x / 2^16 is exact): the same matrices, one sin and cos. */
static void premul_rot(mbc_mat4 *m, mbc_mat4 *rot, mbc_angle_t a, void (*rotf)(mbc_mat4 *, mbc_angle_t))
{
    mbc_mat4 t;
    if (a == 0)
        return;
    rotf(&t, a);
    mbc_mat4_mul(&t, m, m);
    if (rot)
        mbc_mat4_mul(&t, rot, rot);
}

/* T Rz Rx Ry S, and in rot (when not NULL) Rz Rx Ry alone. */
static void pose_compose(const mbc_pose *p, mbc_mat4 *m, mbc_mat4 *rot)
{
    int i;
    mbc_mat4_scale(m, p->scale_q16, p->scale_q16, p->scale_q16);
    if (rot)
        mbc_mat4_identity(rot);
    premul_rot(m, rot, p->rot[1], mbc_mat4_rot_y);
    premul_rot(m, rot, p->rot[0], mbc_mat4_rot_x);
    premul_rot(m, rot, p->rot[2], mbc_mat4_rot_z);
    for (i = 0; i < 3; i++)
        m->m[i][3] = mbc_add_sat32(m->m[i][3], p->translate_q16[i]);
}

void mbc_pose_matrix(const mbc_pose *p, mbc_mat4 *m)
{
    pose_compose(p, m, NULL);
}

/* Each rotation built once for both products (the decoder lights with the
 * rotation and transforms with the whole: M4 -6 K instructions a frame
 * against two mbc_pose_matrix calls, whose sin and cos are the cost), a
 * rotation by 0 skipped (R(0) = I and I m = m exactly: the same matrices;
 * tests/test_transform.c compares both with the explicit products). */
void mbc_pose_matrices(const mbc_pose *p, mbc_mat4 *m, mbc_mat4 *rot)
{
    pose_compose(p, m, rot);
}

/* The camera's world matrix is T(eye) Ry(yaw) Rx(pitch), looking along its
 * -z; the viewing matrix is its inverse, then z flipped so the camera looks
 * along +z in a left-handed eye space (SPEC 2):
 * V = diag(1, 1, -1) Rx(-pitch) Ry(-yaw) T(-eye). */
void mbc_camera_matrix(const mbc_camera *c, mbc_mat4 *m)
{
    int j;
    mbc_mat4_translate(m, mbc_neg_sat32(c->eye_q16[0]), mbc_neg_sat32(c->eye_q16[1]),
                       mbc_neg_sat32(c->eye_q16[2]));
    premul_rot(m, NULL, (mbc_angle_t)-c->yaw, mbc_mat4_rot_y);
    premul_rot(m, NULL, (mbc_angle_t)-c->pitch, mbc_mat4_rot_x);
    for (j = 0; j < 4; j++)
        m->m[2][j] = mbc_neg_sat32(m->m[2][j]);
}

int mbc_persp_init(mbc_persp *p, mbc_q16_t d_q16, mbc_q16_t f_q16, mbc_q16_t hx_q16,
                   mbc_q16_t hy_q16, int32_t width, int32_t height)
{
    /* F <= 4096 units and F / (F - D) <= 256 keep the depth arithmetic in int64 */
    if (!p || d_q16 <= 0 || f_q16 <= d_q16 || f_q16 > 4096 * 65536 || hx_q16 <= 0 || hy_q16 <= 0 ||
        width < 1 || width > 4096 || height < 1 || height > 4096 ||
        (int64_t)f_q16 > 256 * ((int64_t)f_q16 - d_q16))
        return MBC_EINVAL;
    p->d_q16 = d_q16;
    p->f_q16 = f_q16;
    p->hx_q16 = hx_q16;
    p->hy_q16 = hy_q16;
    p->width = width;
    p->height = height;
    /* D * width / (2 h_x): pixels per unit of x_E / z_E (Q16.16, rounded) */
    p->kx_q16 = mbc_sat32(((int64_t)d_q16 * width * 65536 + hx_q16) / (2 * (int64_t)hx_q16));
    p->ky_q16 = mbc_sat32(((int64_t)d_q16 * height * 65536 + hy_q16) / (2 * (int64_t)hy_q16));
    /* F / (F - D) in Q16.16 */
    p->zk_q16 = mbc_sat32(((int64_t)f_q16 * 65536 + (f_q16 - d_q16) / 2) / (f_q16 - d_q16));
    return MBC_OK;
}

int mbc_persp_init_fovy(mbc_persp *p, mbc_q16_t d_q16, mbc_q16_t f_q16, mbc_angle_t fovy,
                        int32_t width, int32_t height)
{
    int64_t s, c, hy;
    if (fovy <= 0 || fovy >= MBC_ANGLE_HALF || height < 1)
        return MBC_EINVAL;
    /* tan(a / 2) = sin a / (1 + cos a): no halving of the angle, no rounding there */
    s = mbc_sin_q30(fovy);
    c = ((int64_t)1 << 30) + mbc_cos_q30(fovy);
    hy = ((int64_t)d_q16 * s + c / 2) / c;                 /* D tan(fovy / 2) */
    return mbc_persp_init(p, d_q16, f_q16, mbc_sat32((hy * width + height / 2) / height),
                          mbc_sat32(hy), width, height);
}

/* Round-to-nearest signed division of a 64-bit numerator by a positive divisor. */
static int64_t div_round(int64_t n, int64_t d)
{
    return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

int mbc_project(const mbc_persp *p, const mbc_q16_t eye_q16[3], mbc_q16_t *x_px_q16,
                mbc_q16_t *y_px_q16, uint16_t *z16)
{
    int64_t ze = eye_q16[2], z;
    if (ze < p->d_q16)
        return MBC_EVALUE;
    /* eq 3.4: x_S = D x_E / (h z_E), mapped to pixels: (x_S + 1) width / 2 */
    *x_px_q16 = mbc_sat32((int64_t)p->width * 32768 + div_round((int64_t)eye_q16[0] * p->kx_q16, ze));
    *y_px_q16 = mbc_sat32((int64_t)p->height * 32768 - div_round((int64_t)eye_q16[1] * p->ky_q16, ze));
    /* z_S = F (1 - D / z_E) / (F - D), times 65535; beyond F it saturates */
    if (ze >= p->f_q16) {
        *z16 = 65535;
        return MBC_OK;
    }
    z = div_round((ze - p->d_q16) << 30, ze);               /* 1 - D / z_E, Q30 */
    z = mbc_shr_round64(z * p->zk_q16, 16);                  /* z_S, Q30 */
    z = mbc_shr_round64(z * 65535, 30);
    *z16 = (uint16_t)(z > 65535 ? 65535 : z < 0 ? 0 : z);
    return MBC_OK;
}
