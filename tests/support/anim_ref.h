/* Double-precision reference of the transformation and animation engines
 * (TESTS ONLY, docs/animation.md): the same equations as include/mbc/
 * transform.h and include/mbc/anim.h, written the plain way in double so the
 * fixed-point engines can be checked against them with stated tolerances.
 *
 *   modelling   M = T Rz Rx Ry S                            (SPEC 2, 6.1)
 *   viewing     V = Fz Rx(-pitch) Ry(-yaw) T(-eye), Fz = diag(1, 1, -1, 1)
 *   perspective x_px = w/2 + (D w / (2 h_x)) x_E / z_E,
 *               y_px = h/2 - (D h / (2 h_y)) y_E / z_E,
 *               z16  = 65535 F (1 - D / z_E) / (F - D)       (eq 3.4)
 *   extension   E += (E_dst - E) / n, n frames left           (eq 6.1-6.2)
 *   AU          V_k += D (E - E_stat) / 100 * w_k / 32768     (eq 6.3-6.5, 4.1)
 *   jaw         Rodrigues rotation about the jaw axis through the pivot by
 *               w_k / 32768 * max_angle * E_jaw / 100 degrees (after the AUs)
 *   FEP         E_dst = E_stat + (pct - E_stat) * intensity / 100 for listed
 *               AUs, E_stat for every other AU; all clamped to [min, max]
 *   normals     normalised sum of the adjacent faces' (b - a) x (c - a)
 *
 * Inputs that the engines hold in fixed point (binary angles, Q16.16 poses,
 * model data) are converted exactly; all arithmetic is then double. Model
 * data is read only through the mbc_model accessors (include/mbc/model.h). */
#ifndef MBC_TESTS_ANIM_REF_H
#define MBC_TESTS_ANIM_REF_H

#include <stddef.h>
#include <stdint.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/transform.h"

typedef struct ar_mat4 { double m[4][4]; } ar_mat4;

typedef struct ar_persp {
    double d, f, hx, hy;
    int width, height;
} ar_persp;

/* ---- Conversions --------------------------------------------------------- */
double ar_angle_rad(mbc_angle_t a);              /* a * 2 pi / 65536, exact in double */
double ar_q16(int32_t v);                        /* v / 65536 */

/* ---- Matrices (row-major, column vectors, like mbc_mat4) --------------- */
void ar_identity(ar_mat4 *m);
void ar_mul(const ar_mat4 *a, const ar_mat4 *b, ar_mat4 *out); /* out may alias */
void ar_translate(ar_mat4 *m, double x, double y, double z);
void ar_scale(ar_mat4 *m, double sx, double sy, double sz);
void ar_rot_x(ar_mat4 *m, double rad);
void ar_rot_y(ar_mat4 *m, double rad);
void ar_rot_z(ar_mat4 *m, double rad);
void ar_apply(const ar_mat4 *m, const double p[3], double out[3]);
void ar_apply_dir(const ar_mat4 *m, const double d[3], double out[3]);
/* T Rz Rx Ry S of a (fixed-point) pose. */
void ar_pose_matrix(const mbc_pose *p, ar_mat4 *m);
/* Fz Rx(-pitch) Ry(-yaw) T(-eye) of a (fixed-point) camera. */
void ar_camera_matrix(const mbc_camera *c, ar_mat4 *m);

/* ---- Perspective (eq 3.4) ---------------------------------------------- */
void ar_persp_init(ar_persp *p, double d, double f, double hx, double hy, int width, int height);
/* h_y = D tan(fovy / 2), h_x = h_y * width / height; fovy a binary angle. */
void ar_persp_init_fovy(ar_persp *p, double d, double f, mbc_angle_t fovy, int width, int height);
/* Pixel coordinates (x right, y down, pixel centres at +0.5) and z16 in
 * 0..65535 (unrounded). Returns 0, or -1 when z_E < D. */
int ar_project(const ar_persp *p, const double eye[3], double *x_px, double *y_px, double *z16);

/* ---- Animation --------------------------------------------------------- */
/* One frame of eq 6.1-6.2: e + (dst - e) / n (n >= 1 frames left). */
double ar_ext_step(double e, double dst, uint32_t n);
/* Extension e (percent) of AU i clamped to its [min, max]. */
double ar_clamp_ext(const mbc_model *m, uint32_t au, double e);
/* Stationary extensions (percent) of every AU: ext[0 .. au_count). */
void ar_stationary(const mbc_model *m, double *ext);
/* Destinations of every AU for FEP `fep` at intensity percent (clamped to
 * 0..100): listed AUs E_stat + (pct - E_stat) * intensity / 100, the others
 * E_stat, all clamped to the AU's range. */
void ar_fep_destinations(const mbc_model *m, uint32_t fep, double intensity_pct, double *dst);
/* The model's rest mesh as doubles: 3 * vertex_count values. */
void ar_rest_mesh(const mbc_model *m, double *xyz);
/* Deform rest mesh `rest` (3 * V doubles) by the AU extensions ext[au_count]
 * (percent, clamped here): AU displacements summed over the rest mesh (the
 * jaw AU excluded when the model has a jaw), then the jaw rotation. */
void ar_deform(const mbc_model *m, const double *rest, const double *ext, double *out);
/* Vertex normals (3 * V) of positions xyz: normalised sum of the adjacent
 * triangles' unnormalised cross products; (0, 0, 0) where that sum is 0. */
void ar_normals(const mbc_model *m, const double *xyz, double *nrm);

/* The whole chain for one model-space point: eye = V M p, then eq 3.4.
 * Returns ar_project's result. */
int ar_screen(const ar_mat4 *view_model, const ar_persp *p, const double pos[3], double scr[3]);

#endif
