/* Helpers shared by tests/test_render*.c (host only: float, heap, stdio are
 * fine here). Meshes, eye-space transforms, renderer set-up, images, and an
 * exact coverage reference computed from the renderer's own Q8 vertices. */
#ifndef TEST_RENDER_COMMON_H
#define TEST_RENDER_COMMON_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/error.h"
#include "mbc/render.h"
#include "render_internal.h"

#define TR_PI 3.14159265358979323846

/* ---- Meshes (model space, double) --------------------------------------------- */
typedef struct tr_mesh {
    int nv, nt;
    double *p;          /* 3 a vertex */
    uint16_t *tris;     /* 3 a triangle, CCW seen from outside */
} tr_mesh;

static inline void tr_mesh_free(tr_mesh *m)
{
    free(m->p);
    free(m->tris);
    memset(m, 0, sizeof(*m));
}

/* UV ellipsoid with half-axes rx, ry, rz: poles on the y axis, nlat bands, nlon segments
 * (the benchmark's layout: longitude -180 at the back, increasing to +x). */
static inline tr_mesh tr_uv_sphere(int nlat, int nlon, double rx, double ry, double rz)
{
    tr_mesh m;
    int i, j, t = 0;
    m.nv = (nlat - 1) * nlon + 2;
    m.nt = 2 * nlon * (nlat - 1);
    m.p = calloc((size_t)m.nv * 3, sizeof(double));
    m.tris = calloc((size_t)m.nt * 3, sizeof(uint16_t));
    m.p[0] = 0; m.p[1] = ry; m.p[2] = 0;
    for (i = 1; i < nlat; i++) {
        double lat = TR_PI / 2 - TR_PI * i / nlat;
        for (j = 0; j < nlon; j++) {
            double lon = -TR_PI + 2 * TR_PI * j / nlon;
            double *q = m.p + 3 * (1 + (i - 1) * nlon + j);
            q[0] = rx * cos(lat) * sin(lon);
            q[1] = ry * sin(lat);
            q[2] = rz * cos(lat) * cos(lon);
        }
    }
    m.p[3 * (m.nv - 1) + 1] = -ry;
#define TR_VID(i, j) ((uint16_t)(1 + ((i) - 1) * nlon + ((j) % nlon)))
    for (j = 0; j < nlon; j++) {
        m.tris[t++] = 0; m.tris[t++] = TR_VID(1, j); m.tris[t++] = TR_VID(1, j + 1);
    }
    for (i = 1; i < nlat - 1; i++)
        for (j = 0; j < nlon; j++) {
            m.tris[t++] = TR_VID(i, j); m.tris[t++] = TR_VID(i + 1, j); m.tris[t++] = TR_VID(i + 1, j + 1);
            m.tris[t++] = TR_VID(i, j); m.tris[t++] = TR_VID(i + 1, j + 1); m.tris[t++] = TR_VID(i, j + 1);
        }
    for (j = 0; j < nlon; j++) {
        m.tris[t++] = TR_VID(nlat - 1, j); m.tris[t++] = (uint16_t)(m.nv - 1);
        m.tris[t++] = TR_VID(nlat - 1, j + 1);
    }
#undef TR_VID
    return m;
}

/* Cube [-1, 1]^3, each face an n x n grid of quads (2 triangles each). */
static inline tr_mesh tr_cube(int n)
{
    static const int axes[6][3] = {{0, 1, 2}, {0, 1, 2}, {1, 2, 0}, {1, 2, 0}, {2, 0, 1}, {2, 0, 1}};
    tr_mesh m;
    int f, i, j, v = 0, t = 0;
    m.nv = 6 * (n + 1) * (n + 1);
    m.nt = 6 * 2 * n * n;
    m.p = calloc((size_t)m.nv * 3, sizeof(double));
    m.tris = calloc((size_t)m.nt * 3, sizeof(uint16_t));
    for (f = 0; f < 6; f++) {
        double s = (f & 1) ? 1.0 : -1.0;
        int a = axes[f][0], b = axes[f][1], c = axes[f][2], base = v;
        for (i = 0; i <= n; i++)
            for (j = 0; j <= n; j++) {
                double *q = m.p + 3 * v++;
                q[a] = -1.0 + 2.0 * i / n;
                q[b] = -1.0 + 2.0 * j / n;
                q[c] = s;
            }
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                uint16_t p00 = (uint16_t)(base + i * (n + 1) + j), p10 = (uint16_t)(p00 + n + 1);
                uint16_t p01 = (uint16_t)(p00 + 1), p11 = (uint16_t)(p10 + 1);
                /* outward CCW: (a, b, c) right-handed; flip for the negative face */
                if (s > 0) {
                    m.tris[t++] = p00; m.tris[t++] = p10; m.tris[t++] = p11;
                    m.tris[t++] = p00; m.tris[t++] = p11; m.tris[t++] = p01;
                } else {
                    m.tris[t++] = p00; m.tris[t++] = p11; m.tris[t++] = p10;
                    m.tris[t++] = p00; m.tris[t++] = p01; m.tris[t++] = p11;
                }
            }
    }
    return m;
}

/* ---- Eye space ------------------------------------------------------------------ */
/* Rotation (yaw about y, then pitch about x, then roll about z) and a
 * translation, model (right-handed, +z towards the viewer) to mbc's eye
 * space (left-handed, looking along +z): z_E = dist - z_rotated. */
typedef struct tr_pose {
    double m[3][3], t[3];
} tr_pose;

static inline tr_pose tr_pose_make(double yaw_deg, double pitch_deg, double roll_deg, double tx,
                                   double ty, double dist)
{
    double y = yaw_deg * TR_PI / 180, p = pitch_deg * TR_PI / 180, r = roll_deg * TR_PI / 180;
    double ry[3][3] = {{cos(y), 0, sin(y)}, {0, 1, 0}, {-sin(y), 0, cos(y)}};
    double rx[3][3] = {{1, 0, 0}, {0, cos(p), -sin(p)}, {0, sin(p), cos(p)}};
    double rz[3][3] = {{cos(r), -sin(r), 0}, {sin(r), cos(r), 0}, {0, 0, 1}};
    double a[3][3], b[3][3];
    tr_pose o;
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            a[i][j] = 0;
            for (k = 0; k < 3; k++) a[i][j] += rx[i][k] * ry[k][j];
        }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            b[i][j] = 0;
            for (k = 0; k < 3; k++) b[i][j] += rz[i][k] * a[k][j];
        }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            o.m[i][j] = (i == 2 ? -1.0 : 1.0) * b[i][j];
    o.t[0] = tx;
    o.t[1] = ty;
    o.t[2] = dist;
    return o;
}

static inline void tr_to_eye(const tr_pose *ps, const double *p, double e[3])
{
    int i;
    for (i = 0; i < 3; i++)
        e[i] = ps->m[i][0] * p[0] + ps->m[i][1] * p[1] + ps->m[i][2] * p[2] + ps->t[i];
}

static inline int32_t tr_q16(double v) { return (int32_t)floor(v * 65536.0 + 0.5); }

/* Eye-space Q16.16 positions of a mesh under a pose (malloc'd). */
static inline int32_t *tr_eye_q16(const tr_mesh *m, const tr_pose *ps)
{
    int32_t *e = malloc((size_t)m->nv * 3 * sizeof(int32_t));
    int i, k;
    for (i = 0; i < m->nv; i++) {
        double q[3];
        tr_to_eye(ps, m->p + 3 * i, q);
        for (k = 0; k < 3; k++)
            e[3 * i + k] = tr_q16(q[k]);
    }
    return e;
}

/* ---- Renderer ---------------------------------------------------------------------- */
typedef struct tr_ctx {
    void *mem;
    mbc_render *r;
    int w, h, band, fmt;
    uint8_t *frame;     /* whole frame, bpp * w * h */
    uint8_t *bands[2];
    size_t stride;
    unsigned acks;      /* band callback: acknowledge immediately */
} tr_ctx;

static inline void tr_band_copy(void *user, unsigned buf, const void *pixels, size_t stride,
                                unsigned y, unsigned lines)
{
    tr_ctx *c = user;
    unsigned k;
    for (k = 0; k < lines; k++)
        memcpy(c->frame + (size_t)(y + k) * c->stride, (const uint8_t *)pixels + k * stride,
               c->stride);
    if (c->acks)
        mbc_render_band_done(c->r, buf);
}

/* A renderer for w x h, band lines (h: whole frame into c->frame), format,
 * its band memory at least band_min bytes. */
static inline int tr_open_min(tr_ctx *c, int w, int h, int band, int fmt, int max_v, int max_t,
                              uint32_t band_min)
{
    mbc_render_config cfg;
    size_t size;
    int err;
    memset(c, 0, sizeof(*c));
    c->w = w;
    c->h = h;
    c->band = band;
    c->fmt = fmt;
    c->stride = (size_t)w * (fmt == MBC_PIX_RGB565 ? 2u : 3u);
    memset(&cfg, 0, sizeof(cfg));
    cfg.width = (uint16_t)w;
    cfg.height = (uint16_t)h;
    cfg.band_lines = (uint16_t)band;
    cfg.max_vertices = (uint16_t)max_v;
    cfg.max_triangles = (uint16_t)max_t;
    cfg.format = (uint8_t)fmt;
    cfg.band_memory_min = band_min;
    size = mbc_render_size_config(&cfg);
    if (!size)
        return MBC_EINVAL;
    c->mem = malloc(size);
    c->frame = calloc((size_t)h, c->stride);
    err = mbc_render_init(&c->r, c->mem, size, &cfg);
    if (err)
        return err;
    if (band == h)
        return mbc_render_set_output(c->r, c->frame, NULL, c->stride, 1, NULL, NULL);
    c->bands[0] = calloc((size_t)band, c->stride);
    c->bands[1] = calloc((size_t)band, c->stride);
    c->acks = 1;
    return mbc_render_set_output(c->r, c->bands[0], c->bands[1], c->stride, 0, tr_band_copy, c);
}

static inline int tr_open(tr_ctx *c, int w, int h, int band, int fmt, int max_v, int max_t)
{
    return tr_open_min(c, w, h, band, fmt, max_v, max_t, 0);
}

static inline void tr_close(tr_ctx *c)
{
    free(c->mem);
    free(c->frame);
    free(c->bands[0]);
    free(c->bands[1]);
    memset(c, 0, sizeof(*c));
}

/* A textured mesh (no normals, intensities or shades): nv vertices at pos
 * (Q16.16 eye space), uv per vertex, nt triangles, flags per triangle or NULL. */
static inline mbc_render_mesh tr_textured_mesh(int nv, int nt, const int32_t *pos, const uint16_t *uv,
                                               const uint16_t *tris, const uint8_t *flags)
{
    mbc_render_mesh m;
    memset(&m, 0, sizeof(m));
    m.vertex_count = (uint32_t)nv;
    m.triangle_count = (uint32_t)nt;
    m.pos_q16 = pos;
    m.uv = uv;
    m.tris = tris;
    m.tri_flags = flags;
    return m;
}

/* The camera of the shared benchmark: fovy 30 degrees, D = 4, F = 9. */
static inline mbc_render_camera tr_camera(int w, int h, double d, double f, double fovy_deg)
{
    mbc_render_camera cam;
    double t = d * tan(fovy_deg * TR_PI / 360.0);
    cam.near_q16 = tr_q16(d);
    cam.far_q16 = tr_q16(f);
    cam.hy_q16 = tr_q16(t);
    cam.hx_q16 = tr_q16(t * w / h);
    return cam;
}

/* Pixel (x, y) as 0xRRGGBB (RGB565 expanded by bit replication). */
static inline uint32_t tr_px(const tr_ctx *c, int x, int y)
{
    const uint8_t *p = c->frame + (size_t)y * c->stride;
    if (c->fmt == MBC_PIX_RGB565) {
        uint16_t v = ((const uint16_t *)(const void *)p)[x];
        uint32_t r = v >> 11, g = (v >> 5) & 63, b = v & 31;
        return ((r << 3 | r >> 2) << 16) | ((g << 2 | g >> 4) << 8) | (b << 3 | b >> 2);
    }
    p += 3 * x;
    return ((uint32_t)p[0] << 16) | ((uint32_t)p[1] << 8) | p[2];
}

/* Count value of pixel (x, y) in MBC_RENDER_COUNT mode. */
static inline unsigned tr_count(const tr_ctx *c, int x, int y)
{
    const uint8_t *p = c->frame + (size_t)y * c->stride;
    if (c->fmt == MBC_PIX_RGB565)
        return ((const uint16_t *)(const void *)p)[x];
    return p[3 * x];
}

/* ---- Exact coverage reference ------------------------------------------------------ */
/* Does triangle (a, b, c) of Q8 screen points cover the centre of pixel
 * (px, py) under the renderer's stated rule: inside, or on a left edge, or on
 * a horizontal bottom edge (rows go down)? Exact integer arithmetic. */
static inline int tr_covers(const int32_t a[2], const int32_t b[2], const int32_t c[2], int px,
                            int py)
{
    const int32_t *v[3];
    int64_t X = (int64_t)px * 256 + 128, Y = (int64_t)py * 256 + 128;
    int64_t area = (int64_t)(b[0] - a[0]) * (c[1] - a[1]) - (int64_t)(c[0] - a[0]) * (b[1] - a[1]);
    int k;
    if (area == 0)
        return 0;
    /* orient so that the interior is on the positive side */
    v[0] = a;
    v[1] = area > 0 ? b : c;
    v[2] = area > 0 ? c : b;
    for (k = 0; k < 3; k++) {
        const int32_t *p = v[k], *q = v[(k + 1) % 3];
        int64_t ex = q[0] - p[0], ey = q[1] - p[1];
        int64_t e = ex * (Y - p[1]) - ey * (X - p[0]); /* > 0: interior side */
        if (e < 0)
            return 0;
        if (e == 0) {
            /* on the edge: with this orientation a left edge (interior at larger
             * x) runs upwards (ey < 0) and a horizontal bottom edge (interior
             * above it) runs leftwards (ey == 0, ex < 0) */
            if (!(ey < 0 || (ey == 0 && ex < 0)))
                return 0;
        }
    }
    return 1;
}

/* Q8 screen position of the renderer's vertex-cache slot i. */
static inline void tr_vert_q8(const mbc_render *r, uint32_t i, int32_t out[2])
{
    out[0] = r->vert[i].x_q8;
    out[1] = r->vert[i].y_q8;
}

/* ---- Texturing reference ------------------------------------------------------- */
/* The nearest front-facing (or any, cull = 0) triangle hit by the ray through
 * the centre of pixel (px, py) for a camera (D, h_x, h_y) and its texture
 * coordinate there, interpolated with the 3D barycentrics of the hit (that
 * is perspective-correct by construction). tri_uv: per triangle 3 (u, v)
 * pairs in texture units (0..1, seam and pole already applied). Returns
 * the hit depth z_E or 0 when nothing is hit (or the hit is within `edge`
 * of a triangle edge in barycentric terms, to keep coverage questions out). */
static inline double tr_ref_uv_bb(const double *eye, const uint16_t *tris, int nt,
                                  const double *tri_uv, const double *bbox, int w, int h, double d,
                                  double hx, double hy, double px, double py, int cull, double edge,
                                  double *u, double *v)
{
    double dx = ((px + 0.5) / w * 2 - 1) * hx / d, dy = (1 - (py + 0.5) / h * 2) * hy / d;
    double best = 0, bu = 0, bv = 0;
    int t, near_edge = 0;
    for (t = 0; t < nt; t++) {
        const double *a = eye + 3 * tris[3 * t], *b = eye + 3 * tris[3 * t + 1];
        const double *c = eye + 3 * tris[3 * t + 2];
        double e1[3], e2[3], pv[3], tv[3], qv[3], det, l1, l2, z;
        int k;
        if (bbox && (dx < bbox[4 * t] || dx > bbox[4 * t + 1] || dy < bbox[4 * t + 2] ||
                     dy > bbox[4 * t + 3]))
            continue;
        for (k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = c[k] - a[k];
            tv[k] = -a[k];
        }
        pv[0] = dy * e2[2] - e2[1];
        pv[1] = e2[0] - dx * e2[2];
        pv[2] = dx * e2[1] - dy * e2[0];
        det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (fabs(det) < 1e-15 || (cull && det > 0))
            continue;
        l1 = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
        qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
        qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        l2 = (dx * qv[0] + dy * qv[1] + qv[2]) / det;
        z = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det; /* ray parameter = z_E */
        if (l1 < -1e-12 || l2 < -1e-12 || l1 + l2 > 1 + 1e-12 || z < d)
            continue;
        if (best == 0 || z < best) {
            const double *uv = tri_uv + 6 * t;
            best = z;
            bu = (1 - l1 - l2) * uv[0] + l1 * uv[2] + l2 * uv[4];
            bv = (1 - l1 - l2) * uv[1] + l1 * uv[3] + l2 * uv[5];
            near_edge = l1 < edge || l2 < edge || l1 + l2 > 1 - edge;
        }
    }
    if (best == 0 || near_edge)
        return 0;
    *u = bu;
    *v = bv;
    return best;
}

static inline double tr_ref_uv(const double *eye, const uint16_t *tris, int nt,
                               const double *tri_uv, int w, int h, double d, double hx, double hy,
                               double px, double py, int cull, double edge, double *u, double *v)
{
    return tr_ref_uv_bb(eye, tris, nt, tri_uv, NULL, w, h, d, hx, hy, px, py, cull, edge, u, v);
}

/* Ray-slope bounding boxes (x/z, y/z; 4 a triangle, padded) of triangles
 * whose corners all lie in front of the eye, for tr_ref_uv_bb (malloc'd). */
static inline double *tr_ref_bboxes(const double *eye, const uint16_t *tris, int nt)
{
    double *bb = malloc((size_t)nt * 4 * sizeof(double));
    int t, k;
    for (t = 0; t < nt; t++) {
        double *o = bb + 4 * t;
        o[0] = o[2] = 1e300;
        o[1] = o[3] = -1e300;
        for (k = 0; k < 3; k++) {
            const double *p = eye + 3 * tris[3 * t + k];
            double x = p[0] / p[2], y = p[1] / p[2];
            if (x < o[0]) o[0] = x;
            if (x > o[1]) o[1] = x;
            if (y < o[2]) o[2] = y;
            if (y > o[3]) o[3] = y;
        }
        o[0] -= 1e-9; o[1] += 1e-9; o[2] -= 1e-9; o[3] += 1e-9;
    }
    return bb;
}

/* A texture whose texel (i, j) is RGB888 (i, 2 j, 77): a rendered pixel
 * names the texel it sampled (width <= 256, height <= 128). */
static inline uint8_t *tr_index_texture(int w, int h)
{
    uint8_t *t = malloc((size_t)w * h * 3);
    int i, j;
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++) {
            uint8_t *p = t + 3 * ((size_t)j * w + i);
            p[0] = (uint8_t)i;
            p[1] = (uint8_t)(2 * j);
            p[2] = 77;
        }
    return t;
}

/* ---- Images --------------------------------------------------------------------- */
static inline int tr_write_ppm(const char *path, const uint8_t *rgb, int w, int h)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    fprintf(f, "P6\n%d %d\n255\n", w, h);
    fwrite(rgb, 1, (size_t)w * h * 3, f);
    return fclose(f);
}

/* Reads a P6 written by tr_write_ppm (malloc'd) or NULL. */
static inline uint8_t *tr_read_ppm(const char *path, int *w, int *h)
{
    FILE *f = fopen(path, "rb");
    uint8_t *rgb;
    int maxv;
    if (!f)
        return NULL;
    if (fscanf(f, "P6 %d %d %d", w, h, &maxv) != 3 || maxv != 255 || fgetc(f) == EOF ||
        *w <= 0 || *h <= 0 || *w > 4096 || *h > 4096) {
        fclose(f);
        return NULL;
    }
    rgb = malloc((size_t)*w * (size_t)*h * 3);
    if (fread(rgb, 1, (size_t)*w * (size_t)*h * 3, f) != (size_t)*w * (size_t)*h * 3) {
        free(rgb);
        rgb = NULL;
    }
    fclose(f);
    return rgb;
}

/* The frame as RGB888 (malloc'd). */
static inline uint8_t *tr_rgb(const tr_ctx *c)
{
    uint8_t *o = malloc((size_t)c->w * c->h * 3);
    int x, y;
    for (y = 0; y < c->h; y++)
        for (x = 0; x < c->w; x++) {
            uint32_t v = tr_px(c, x, y);
            uint8_t *p = o + 3 * ((size_t)y * c->w + x);
            p[0] = (uint8_t)(v >> 16);
            p[1] = (uint8_t)(v >> 8);
            p[2] = (uint8_t)v;
        }
    return o;
}

#endif
