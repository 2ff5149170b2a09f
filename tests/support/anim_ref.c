/* Double-precision reference of the transformation and animation engines
 * (tests only; see anim_ref.h for the equations). */
#include "support/anim_ref.h"

#include <math.h>
#include <string.h>

#define AR_PI 3.14159265358979323846

double ar_angle_rad(mbc_angle_t a) { return (double)a * (2.0 * AR_PI / 65536.0); }
double ar_q16(int32_t v) { return (double)v / 65536.0; }

/* ---- Matrices ------------------------------------------------------------ */
void ar_identity(ar_mat4 *m)
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            m->m[i][j] = i == j ? 1.0 : 0.0;
}

void ar_mul(const ar_mat4 *a, const ar_mat4 *b, ar_mat4 *out)
{
    ar_mat4 r;
    int i, j, k;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double s = 0.0;
            for (k = 0; k < 4; k++)
                s += a->m[i][k] * b->m[k][j];
            r.m[i][j] = s;
        }
    *out = r;
}

void ar_translate(ar_mat4 *m, double x, double y, double z)
{
    ar_identity(m);
    m->m[0][3] = x;
    m->m[1][3] = y;
    m->m[2][3] = z;
}

void ar_scale(ar_mat4 *m, double sx, double sy, double sz)
{
    ar_identity(m);
    m->m[0][0] = sx;
    m->m[1][1] = sy;
    m->m[2][2] = sz;
}

void ar_rot_x(ar_mat4 *m, double rad)
{
    double c = cos(rad), s = sin(rad);
    ar_identity(m);
    m->m[1][1] = c;
    m->m[1][2] = -s;
    m->m[2][1] = s;
    m->m[2][2] = c;
}

void ar_rot_y(ar_mat4 *m, double rad)
{
    double c = cos(rad), s = sin(rad);
    ar_identity(m);
    m->m[0][0] = c;
    m->m[0][2] = s;
    m->m[2][0] = -s;
    m->m[2][2] = c;
}

void ar_rot_z(ar_mat4 *m, double rad)
{
    double c = cos(rad), s = sin(rad);
    ar_identity(m);
    m->m[0][0] = c;
    m->m[0][1] = -s;
    m->m[1][0] = s;
    m->m[1][1] = c;
}

void ar_apply(const ar_mat4 *m, const double p[3], double out[3])
{
    double r[3];
    int i;
    for (i = 0; i < 3; i++)
        r[i] = m->m[i][0] * p[0] + m->m[i][1] * p[1] + m->m[i][2] * p[2] + m->m[i][3];
    memcpy(out, r, sizeof r);
}

void ar_apply_dir(const ar_mat4 *m, const double d[3], double out[3])
{
    double r[3];
    int i;
    for (i = 0; i < 3; i++)
        r[i] = m->m[i][0] * d[0] + m->m[i][1] * d[1] + m->m[i][2] * d[2];
    memcpy(out, r, sizeof r);
}

void ar_pose_matrix(const mbc_pose *p, ar_mat4 *m)
{
    ar_mat4 t, r;
    double s = ar_q16(p->scale_q16);
    ar_translate(m, ar_q16(p->translate_q16[0]), ar_q16(p->translate_q16[1]),
                 ar_q16(p->translate_q16[2]));
    ar_rot_z(&r, ar_angle_rad(p->rot[2]));
    ar_mul(m, &r, m);
    ar_rot_x(&r, ar_angle_rad(p->rot[0]));
    ar_mul(m, &r, m);
    ar_rot_y(&r, ar_angle_rad(p->rot[1]));
    ar_mul(m, &r, m);
    ar_scale(&t, s, s, s);
    ar_mul(m, &t, m);
}

void ar_camera_matrix(const mbc_camera *c, ar_mat4 *m)
{
    ar_mat4 r;
    ar_scale(m, 1.0, 1.0, -1.0); /* right-handed camera space -> left-handed eye space */
    ar_rot_x(&r, -ar_angle_rad(c->pitch));
    ar_mul(m, &r, m);
    ar_rot_y(&r, -ar_angle_rad(c->yaw));
    ar_mul(m, &r, m);
    ar_translate(&r, -ar_q16(c->eye_q16[0]), -ar_q16(c->eye_q16[1]), -ar_q16(c->eye_q16[2]));
    ar_mul(m, &r, m);
}

/* ---- Perspective (eq 3.4) ------------------------------------------------ */
void ar_persp_init(ar_persp *p, double d, double f, double hx, double hy, int width, int height)
{
    p->d = d;
    p->f = f;
    p->hx = hx;
    p->hy = hy;
    p->width = width;
    p->height = height;
}

void ar_persp_init_fovy(ar_persp *p, double d, double f, mbc_angle_t fovy, int width, int height)
{
    double hy = d * tan(ar_angle_rad(fovy) / 2.0);
    ar_persp_init(p, d, f, hy * (double)width / (double)height, hy, width, height);
}

int ar_project(const ar_persp *p, const double eye[3], double *x_px, double *y_px, double *z16)
{
    double w = (double)p->width, h = (double)p->height;
    if (eye[2] < p->d)
        return -1;
    *x_px = w / 2.0 + (p->d * w / (2.0 * p->hx)) * eye[0] / eye[2];
    *y_px = h / 2.0 - (p->d * h / (2.0 * p->hy)) * eye[1] / eye[2];
    *z16 = 65535.0 * p->f * (1.0 - p->d / eye[2]) / (p->f - p->d);
    return 0;
}

int ar_screen(const ar_mat4 *view_model, const ar_persp *p, const double pos[3], double scr[3])
{
    double eye[3];
    ar_apply(view_model, pos, eye);
    return ar_project(p, eye, &scr[0], &scr[1], &scr[2]);
}

/* ---- Animation ----------------------------------------------------------- */
double ar_ext_step(double e, double dst, uint32_t n)
{
    return n == 0 ? dst : e + (dst - e) / (double)n; /* eq 6.1-6.2 */
}

double ar_clamp_ext(const mbc_model *m, uint32_t au, double e)
{
    mbc_au_info info;
    mbc_model_au(m, au, &info);
    if (e < (double)info.min_pct)
        return (double)info.min_pct;
    if (e > (double)info.max_pct)
        return (double)info.max_pct;
    return e;
}

void ar_stationary(const mbc_model *m, double *ext)
{
    uint32_t i;
    mbc_au_info info;
    for (i = 0; i < m->au_count; i++) {
        mbc_model_au(m, i, &info);
        ext[i] = (double)info.stationary_pct;
    }
}

void ar_fep_destinations(const mbc_model *m, uint32_t fep, double intensity_pct, double *dst)
{
    mbc_fep_info f;
    mbc_au_info info;
    uint32_t k;
    double s = intensity_pct < 0.0 ? 0.0 : intensity_pct > 100.0 ? 100.0 : intensity_pct;
    ar_stationary(m, dst);
    mbc_model_fep(m, fep, &f);
    for (k = f.first; k < (uint32_t)f.first + f.count; k++) {
        uint16_t au;
        int16_t pct;
        mbc_model_fep_entry(m, k, &au, &pct);
        mbc_model_au(m, au, &info);
        dst[au] = ar_clamp_ext(m, au, (double)info.stationary_pct +
                                          ((double)pct - (double)info.stationary_pct) * s / 100.0);
    }
}

void ar_rest_mesh(const mbc_model *m, double *xyz)
{
    uint32_t v;
    int32_t p[3];
    for (v = 0; v < m->vertex_count; v++) {
        mbc_model_vertex(m, v, p);
        xyz[3 * v + 0] = ar_q16(p[0]);
        xyz[3 * v + 1] = ar_q16(p[1]);
        xyz[3 * v + 2] = ar_q16(p[2]);
    }
}

/* Rodrigues: p rotated by angle about unit axis k. */
static void rodrigues(const double k[3], double angle, const double p[3], double out[3])
{
    double c = cos(angle), s = sin(angle);
    double kxp[3], kdp = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    int i;
    kxp[0] = k[1] * p[2] - k[2] * p[1];
    kxp[1] = k[2] * p[0] - k[0] * p[2];
    kxp[2] = k[0] * p[1] - k[1] * p[0];
    for (i = 0; i < 3; i++)
        out[i] = p[i] * c + kxp[i] * s + k[i] * kdp * (1.0 - c);
}

void ar_deform(const mbc_model *m, const double *rest, const double *ext, double *out)
{
    uint32_t i, k, n = m->vertex_count;
    int jaw_au = -1;
    mbc_jaw_info jaw;
    memcpy(out, rest, 3 * n * sizeof *out);
    if (m->has_jaw && mbc_model_jaw(m, &jaw) == MBC_OK)
        jaw_au = jaw.au;
    for (i = 0; i < m->au_count; i++) {
        mbc_au_info au;
        double e, scale, d[3];
        if ((int)i == jaw_au)
            continue;
        mbc_model_au(m, i, &au);
        e = ar_clamp_ext(m, i, ext[i]);
        scale = (e - (double)au.stationary_pct) / 100.0; /* eq 6.3-6.5 about the rest pose */
        for (k = 0; k < 3; k++)
            d[k] = (rest[3 * au.effect + k] - rest[3 * au.attach + k]) * scale;
        for (k = au.influence_first; k < au.influence_first + au.influence_count; k++) {
            uint16_t v, w;
            mbc_model_au_influence(m, k, &v, &w);
            out[3 * v + 0] += d[0] * (double)w / 32768.0; /* eq 4.1, solved by the packer */
            out[3 * v + 1] += d[1] * (double)w / 32768.0;
            out[3 * v + 2] += d[2] * (double)w / 32768.0;
        }
    }
    if (jaw_au >= 0) {
        double axis[3], pivot[3], len, theta;
        for (k = 0; k < 3; k++) {
            axis[k] = ar_q16(jaw.axis_q16[k]);
            pivot[k] = ar_q16(jaw.pivot_q16[k]);
        }
        len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        for (k = 0; k < 3; k++)
            axis[k] /= len;
        theta = ar_q16(jaw.max_angle_deg_q16) * ar_clamp_ext(m, (uint32_t)jaw_au, ext[jaw_au]) / 100.0 *
                (AR_PI / 180.0);
        for (k = 0; k < jaw.vertex_count; k++) {
            uint16_t v, w;
            double p[3], q[3];
            int j;
            mbc_model_jaw_vertex(m, k, &v, &w);
            for (j = 0; j < 3; j++)
                p[j] = out[3 * v + j] - pivot[j];
            rodrigues(axis, theta * (double)w / 32768.0, p, q);
            for (j = 0; j < 3; j++)
                out[3 * v + j] = q[j] + pivot[j];
        }
    }
}

void ar_normals(const mbc_model *m, const double *xyz, double *nrm)
{
    uint32_t t, v, n = m->vertex_count;
    memset(nrm, 0, 3 * n * sizeof *nrm);
    for (t = 0; t < m->triangle_count; t++) {
        uint16_t abc[3];
        const double *a, *b, *c;
        double u[3], w[3], x[3];
        int j, k;
        mbc_model_triangle(m, t, abc);
        a = xyz + 3 * abc[0];
        b = xyz + 3 * abc[1];
        c = xyz + 3 * abc[2];
        for (k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            w[k] = c[k] - a[k];
        }
        x[0] = u[1] * w[2] - u[2] * w[1];
        x[1] = u[2] * w[0] - u[0] * w[2];
        x[2] = u[0] * w[1] - u[1] * w[0];
        for (j = 0; j < 3; j++)
            for (k = 0; k < 3; k++)
                nrm[3 * abc[j] + k] += x[k];
    }
    for (v = 0; v < n; v++) {
        double *p = nrm + 3 * v;
        double len = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (len > 0.0) {
            p[0] /= len;
            p[1] /= len;
            p[2] /= len;
        }
    }
}
