/* Transformation engine (SPEC 2, 6.1): modelling transform (global motion:
 * scale, rotations about X, Y, Z, translation), viewing transform (camera in
 * world space) and the perspective of eq 3.4, as fixed-point 4x4 homogeneous
 * matrices. No float, no heap.
 *
 * Spaces. Model and world: right-handed, +y up, +z out of the face, +x the
 * head's own left. Eye (SPEC 2, RenderMan): left-handed, x right, y up, the
 * camera looks along +z; the viewing matrix includes the z flip. Screen:
 * pixels, origin at the top-left corner of the top-left pixel, y down.
 *
 * Formats: matrices are Q16.16 (rotation entries |m| <= 1.0), points Q16.16
 * model units; angles are binary angles (65536 = one turn, mbc/fixed.h). */
#ifndef MBC_TRANSFORM_H
#define MBC_TRANSFORM_H

#include <stdint.h>
#include "mbc/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Row-major, column vectors: p' = M p. Only affine matrices (last row
 * 0 0 0 1) are built here; the perspective division is eq 3.4 below. */
typedef struct mbc_mat4 { mbc_q16_t m[4][4]; } mbc_mat4;

/* Global motion of the head (SPEC 6.1): p_world = T Rz Rx Ry S p_model
 * (yaw about Y first, then pitch about X, then roll about Z: the order of
 * the shared benchmark's poses). */
typedef struct mbc_pose {
    mbc_angle_t rot[3];       /* about X (pitch), Y (yaw), Z (roll) */
    mbc_q16_t translate_q16[3];
    mbc_q16_t scale_q16;      /* uniform, 1.0 = 65536, > 0 */
} mbc_pose;

/* Camera: position in world space and direction as yaw (about Y), then
 * pitch (about X). Yaw 0, pitch 0 looks along world -z, i.e. at the face of
 * a head at the origin when the camera sits on +z. */
typedef struct mbc_camera {
    mbc_q16_t eye_q16[3];
    mbc_angle_t yaw, pitch;
} mbc_camera;

/* Perspective of eq 3.4: view plane at D (= near plane), far plane F, window
 * half-sizes h_x, h_y (glFrustum(-h_x, h_x, -h_y, h_y, D, F)), viewport
 * width x height pixels. Precomputed by mbc_persp_init(). */
typedef struct mbc_persp {
    mbc_q16_t d_q16, f_q16, hx_q16, hy_q16;
    int32_t width, height;
    mbc_q16_t kx_q16, ky_q16; /* pixels per unit of x_E / z_E: D width / (2 h_x), D height / (2 h_y) */
    mbc_q16_t zk_q16;         /* F / (F - D), for z_S (at most 256) */
} mbc_persp;

void mbc_mat4_identity(mbc_mat4 *m);
/* out = a * b (out may alias a or b); entries rounded to nearest, saturated. */
void mbc_mat4_mul(const mbc_mat4 *a, const mbc_mat4 *b, mbc_mat4 *out);
void mbc_mat4_translate(mbc_mat4 *m, mbc_q16_t x, mbc_q16_t y, mbc_q16_t z);
void mbc_mat4_scale(mbc_mat4 *m, mbc_q16_t sx, mbc_q16_t sy, mbc_q16_t sz);
void mbc_mat4_rot_x(mbc_mat4 *m, mbc_angle_t a);
void mbc_mat4_rot_y(mbc_mat4 *m, mbc_angle_t a);
void mbc_mat4_rot_z(mbc_mat4 *m, mbc_angle_t a);
/* p' = M p for a point (w = 1) / a direction (w = 0); rounded, saturated. */
void mbc_mat4_apply(const mbc_mat4 *m, const mbc_q16_t p[3], mbc_q16_t out[3]);
void mbc_mat4_apply_dir(const mbc_mat4 *m, const mbc_q16_t d[3], mbc_q16_t out[3]);

/* The identity pose (no rotation, no translation, scale 1). */
void mbc_pose_identity(mbc_pose *p);
/* Modelling matrix T Rz Rx Ry S of a pose. */
void mbc_pose_matrix(const mbc_pose *p, mbc_mat4 *m);
/* The same, and in rot the pose's rotation alone (Rz Rx Ry: the matrix of
 * the pose with scale 1 and no translation), from one evaluation of each
 * rotation (the renderer's light takes the rotation, the positions all);
 * m and rot are two different matrices. */
void mbc_pose_matrices(const mbc_pose *p, mbc_mat4 *m, mbc_mat4 *rot);
/* Viewing matrix: world -> left-handed eye space (flip z) of a camera. */
void mbc_camera_matrix(const mbc_camera *c, mbc_mat4 *m);

/* MBC_OK, or MBC_EINVAL unless 0 < D < F <= 4096 units, F / (F - D) <= 256,
 * h_x, h_y > 0, 1 <= width, height <= 4096. */
int mbc_persp_init(mbc_persp *p, mbc_q16_t d_q16, mbc_q16_t f_q16, mbc_q16_t hx_q16,
                   mbc_q16_t hy_q16, int32_t width, int32_t height);
/* Window half-sizes of a vertical field of view: h_y = D tan(fovy / 2),
 * h_x = h_y * width / height (camera.txt of the shared bench). */
int mbc_persp_init_fovy(mbc_persp *p, mbc_q16_t d_q16, mbc_q16_t f_q16, mbc_angle_t fovy,
                        int32_t width, int32_t height);
/* Eq 3.4 for an eye-space point with z_E >= D: pixel coordinates (Q16.16,
 * x right, y down, pixel centres at +0.5) and depth z_S in 0..65535
 * (0 at the near plane, 65535 at the far plane). Returns MBC_OK, or
 * MBC_EVALUE when z_E < D (the caller clips first); screen coordinates
 * saturate for points far outside the window. */
int mbc_project(const mbc_persp *p, const mbc_q16_t eye_q16[3], mbc_q16_t *x_px_q16,
                mbc_q16_t *y_px_q16, uint16_t *z16);

#ifdef __cplusplus
}
#endif
#endif
