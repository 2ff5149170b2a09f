/* Loader for the shared benchmark scene: see bench_scene.h. */
#include "bench_scene.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BENCH_PI 3.14159265358979323846
#define LINE_MAX_LEN 4096
#define MAX_ELEMS 10000000 /* per OBJ element kind */

static void bench_err(const char *path, long line, const char *what)
{
    if (line > 0)
        fprintf(stderr, "mbc_bench: %s:%ld: %s\n", path, line, what);
    else
        fprintf(stderr, "mbc_bench: %s: %s\n", path, what);
}

static FILE *open_file(const char *path, const char *mode)
{
    FILE *f = fopen(path, mode);
    if (!f)
        fprintf(stderr, "mbc_bench: cannot open %s: %s\n", path, strerror(errno));
    return f;
}

/* Reads one line into buf (NUL-terminated, newline stripped).
 * Returns 1 = line, 0 = EOF, -1 = line too long / read error. */
static int read_line(FILE *f, char *buf, size_t size)
{
    size_t n;
    if (!fgets(buf, (int)size, f))
        return ferror(f) ? -1 : 0;
    n = strlen(buf);
    if (n > 0 && buf[n - 1] == '\n') {
        buf[--n] = '\0';
        if (n > 0 && buf[n - 1] == '\r')
            buf[--n] = '\0';
        return 1;
    }
    if (feof(f))
        return 1; /* last line without newline */
    return -1;
}

static const char *skip_ws(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    return s;
}

/* Parses a finite number; advances *s. Returns 0 on success. */
static int parse_double(const char **s, double *out)
{
    char *end;
    double v;
    const char *p = skip_ws(*s);
    if (!*p)
        return -1;
    errno = 0;
    v = strtod(p, &end);
    if (end == p || errno == ERANGE || !isfinite(v))
        return -1;
    if (*end && !isspace((unsigned char)*end))
        return -1;
    *out = v;
    *s = end;
    return 0;
}

static int parse_float(const char **s, float *out)
{
    double d;
    if (parse_double(s, &d) || fabs(d) > 3.0e38)
        return -1;
    *out = (float)d;
    return 0;
}

static int parse_long(const char **s, long *out, int allow_slash)
{
    char *end;
    long v;
    const char *p = skip_ws(*s);
    if (!*p)
        return -1;
    errno = 0;
    v = strtol(p, &end, 10);
    if (end == p || errno == ERANGE)
        return -1;
    if (*end && !isspace((unsigned char)*end) && !(allow_slash && *end == '/'))
        return -1;
    *out = v;
    *s = end;
    return 0;
}

static int at_end(const char *s)
{
    s = skip_ws(s);
    return *s == '\0' || *s == '#';
}

/* Growable arrays. */
typedef struct {
    void *p;
    size_t n, cap, elem;
} vec;

static int vec_push(vec *v, const void *item)
{
    if (v->n == v->cap) {
        size_t cap = v->cap ? v->cap * 2 : 256;
        void *q = realloc(v->p, cap * v->elem);
        if (!q)
            return -1;
        v->p = q;
        v->cap = cap;
    }
    memcpy((char *)v->p + v->n * v->elem, item, v->elem);
    v->n++;
    return 0;
}

static void free_obj(mbc_bench_scene *s)
{
    free(s->verts);
    free(s->texcoords);
    free(s->tri_v);
    free(s->tri_vt);
    free(s->tri_pos);
    free(s->tri_uv);
    s->verts = s->texcoords = s->tri_pos = s->tri_uv = NULL;
    s->tri_v = s->tri_vt = NULL;
    s->vert_count = s->texcoord_count = s->tri_count = 0;
}

/* Resolves an OBJ index (1-based, or negative = relative) to 0-based. */
static int resolve_index(long idx, size_t count, int *out)
{
    long r;
    if (idx > 0)
        r = idx - 1;
    else if (idx < 0)
        r = (long)count + idx;
    else
        return -1;
    if (r < 0 || (size_t)r >= count)
        return -1;
    *out = (int)r;
    return 0;
}

/* One face corner "v/vt" or "v/vt/vn" (vn ignored). */
static int parse_corner(const char **s, size_t nv, size_t nvt, int *vi, int *ti, const char **why)
{
    long a, b, c;
    const char *p = skip_ws(*s);
    if (parse_long(&p, &a, 1)) {
        *why = "bad face vertex index";
        return -1;
    }
    if (*p != '/') {
        *why = "face corner without texture coordinate (need v/vt)";
        return -1;
    }
    p++;
    if (parse_long(&p, &b, 1)) {
        *why = "bad face texture coordinate index";
        return -1;
    }
    if (*p == '/') {
        p++;
        if (parse_long(&p, &c, 0)) {
            *why = "bad face normal index";
            return -1;
        }
    }
    if (*p && !isspace((unsigned char)*p)) {
        *why = "garbage after face corner";
        return -1;
    }
    if (resolve_index(a, nv, vi)) {
        *why = "face vertex index out of range";
        return -2;
    }
    if (resolve_index(b, nvt, ti)) {
        *why = "face texture coordinate index out of range";
        return -2;
    }
    *s = p;
    return 0;
}

int mbc_bench_load_obj(mbc_bench_scene *s, const char *path)
{
    FILE *f;
    char line[LINE_MAX_LEN];
    vec V = {NULL, 0, 0, sizeof(float) * 3}, T = {NULL, 0, 0, sizeof(float) * 2};
    vec FV = {NULL, 0, 0, sizeof(int) * 3}, FT = {NULL, 0, 0, sizeof(int) * 3};
    long ln = 0;
    int r, err = MBC_BENCH_OK;
    size_t i;

    if (!s || !path)
        return MBC_BENCH_EINVAL;
    free_obj(s);
    f = open_file(path, "r");
    if (!f)
        return MBC_BENCH_EIO;
    while ((r = read_line(f, line, sizeof(line))) == 1) {
        const char *p = skip_ws(line);
        ln++;
        if (*p == '\0' || *p == '#')
            continue;
        if (p[0] == 'v' && isspace((unsigned char)p[1])) {
            float xyz[3];
            p += 1;
            if (parse_float(&p, &xyz[0]) || parse_float(&p, &xyz[1]) ||
                parse_float(&p, &xyz[2])) {
                bench_err(path, ln, "malformed 'v' line (need 3 numbers)");
                err = MBC_BENCH_EFORMAT;
                break;
            }
            /* optional w or vertex colour is ignored */
            if (V.n >= MAX_ELEMS || vec_push(&V, xyz)) {
                err = V.n >= MAX_ELEMS ? MBC_BENCH_ERANGE : MBC_BENCH_ENOMEM;
                bench_err(path, ln, "too many vertices / out of memory");
                break;
            }
        } else if (p[0] == 'v' && p[1] == 't' && isspace((unsigned char)p[2])) {
            float st[2];
            p += 2;
            if (parse_float(&p, &st[0]) || parse_float(&p, &st[1])) {
                bench_err(path, ln, "malformed 'vt' line (need 2 numbers)");
                err = MBC_BENCH_EFORMAT;
                break;
            }
            if (T.n >= MAX_ELEMS || vec_push(&T, st)) {
                err = T.n >= MAX_ELEMS ? MBC_BENCH_ERANGE : MBC_BENCH_ENOMEM;
                bench_err(path, ln, "too many texture coordinates / out of memory");
                break;
            }
        } else if (p[0] == 'f' && isspace((unsigned char)p[1])) {
            int vi[3], ti[3], k, rc = 0;
            const char *why = "";
            p += 1;
            for (k = 0; k < 3 && rc == 0; k++)
                rc = parse_corner(&p, V.n, T.n, &vi[k], &ti[k], &why);
            if (rc == 0 && !at_end(p)) {
                rc = -1;
                why = "face with more than 3 corners (only triangles are supported)";
            }
            if (rc) {
                bench_err(path, ln, why);
                err = rc == -2 ? MBC_BENCH_ERANGE : MBC_BENCH_EFORMAT;
                break;
            }
            if (FV.n >= MAX_ELEMS || vec_push(&FV, vi) || vec_push(&FT, ti)) {
                err = FV.n >= MAX_ELEMS ? MBC_BENCH_ERANGE : MBC_BENCH_ENOMEM;
                bench_err(path, ln, "too many faces / out of memory");
                break;
            }
        }
        /* vn, mtllib, usemtl, o, g, s ...: ignored */
    }
    if (err == MBC_BENCH_OK && r < 0) {
        bench_err(path, ln + 1, "line too long or read error");
        err = MBC_BENCH_EFORMAT;
    }
    fclose(f);
    if (err == MBC_BENCH_OK && FV.n == 0) {
        bench_err(path, 0, "no triangles");
        err = MBC_BENCH_EFORMAT;
    }
    if (err == MBC_BENCH_OK) {
        s->tri_pos = malloc(FV.n * 9 * sizeof(float));
        s->tri_uv = malloc(FV.n * 6 * sizeof(float));
        if (!s->tri_pos || !s->tri_uv) {
            free(s->tri_pos);
            free(s->tri_uv);
            s->tri_pos = s->tri_uv = NULL;
            bench_err(path, 0, "out of memory");
            err = MBC_BENCH_ENOMEM;
        }
    }
    if (err != MBC_BENCH_OK) {
        free(V.p);
        free(T.p);
        free(FV.p);
        free(FT.p);
        return err;
    }
    s->verts = V.p;
    s->texcoords = T.p;
    s->tri_v = FV.p;
    s->tri_vt = FT.p;
    s->vert_count = (int)V.n;
    s->texcoord_count = (int)T.n;
    s->tri_count = (int)FV.n;
    for (i = 0; i < FV.n * 3; i++) {
        memcpy(s->tri_pos + 3 * i, s->verts + 3 * (size_t)s->tri_v[i], 3 * sizeof(float));
        memcpy(s->tri_uv + 2 * i, s->texcoords + 2 * (size_t)s->tri_vt[i], 2 * sizeof(float));
    }
    return MBC_BENCH_OK;
}

/* PPM header token: skips whitespace and '#' comments, reads an unsigned int. */
static int ppm_token(FILE *f, long *out)
{
    int c;
    long v = 0;
    int digits = 0;
    for (;;) {
        c = fgetc(f);
        if (c == '#') {
            while ((c = fgetc(f)) != EOF && c != '\n') {
            }
            continue;
        }
        if (c == EOF)
            return -1;
        if (!isspace(c))
            break;
    }
    while (c != EOF && isdigit(c)) {
        if (v > 100000000L)
            return -1;
        v = v * 10 + (c - '0');
        digits++;
        c = fgetc(f);
    }
    if (!digits || (c != EOF && !isspace(c)))
        return -1; /* exactly one whitespace byte ends the last token */
    *out = v;
    return 0;
}

int mbc_bench_load_ppm(mbc_bench_scene *s, const char *path)
{
    FILE *f;
    char magic[2];
    long w, h, maxval;
    size_t bytes;
    uint8_t *pix;

    if (!s || !path)
        return MBC_BENCH_EINVAL;
    free(s->tex_rgb);
    s->tex_rgb = NULL;
    s->tex_width = s->tex_height = 0;
    f = open_file(path, "rb");
    if (!f)
        return MBC_BENCH_EIO;
    if (fread(magic, 1, 2, f) != 2 || magic[0] != 'P' || magic[1] != '6') {
        bench_err(path, 0, "not a binary PPM (magic P6 expected)");
        fclose(f);
        return MBC_BENCH_EFORMAT;
    }
    if (ppm_token(f, &w) || ppm_token(f, &h) || ppm_token(f, &maxval)) {
        bench_err(path, 0, "malformed PPM header");
        fclose(f);
        return MBC_BENCH_EFORMAT;
    }
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
        bench_err(path, 0, "PPM size out of range (1..16384)");
        fclose(f);
        return MBC_BENCH_ERANGE;
    }
    if (maxval != 255) {
        bench_err(path, 0, "PPM maxval must be 255");
        fclose(f);
        return MBC_BENCH_EFORMAT;
    }
    bytes = (size_t)w * (size_t)h * 3u;
    pix = malloc(bytes);
    if (!pix) {
        bench_err(path, 0, "out of memory");
        fclose(f);
        return MBC_BENCH_ENOMEM;
    }
    if (fread(pix, 1, bytes, f) != bytes) {
        bench_err(path, 0, "PPM pixel data truncated");
        free(pix);
        fclose(f);
        return MBC_BENCH_EFORMAT;
    }
    fclose(f);
    s->tex_rgb = pix;
    s->tex_width = (int)w;
    s->tex_height = (int)h;
    return MBC_BENCH_OK;
}

int mbc_bench_load_poses(mbc_bench_scene *s, const char *path)
{
    FILE *f;
    char line[LINE_MAX_LEN];
    vec P = {NULL, 0, 0, sizeof(mbc_bench_pose)};
    long ln = 0;
    int r, err = MBC_BENCH_OK;

    if (!s || !path)
        return MBC_BENCH_EINVAL;
    free(s->poses);
    s->poses = NULL;
    s->pose_count = 0;
    f = open_file(path, "r");
    if (!f)
        return MBC_BENCH_EIO;
    while ((r = read_line(f, line, sizeof(line))) == 1) {
        const char *p = skip_ws(line);
        mbc_bench_pose pose;
        long idx;
        int k, bad = 0;
        ln++;
        if (*p == '\0' || *p == '#')
            continue;
        if (parse_long(&p, &idx, 0) || parse_float(&p, &pose.yaw_deg) ||
            parse_float(&p, &pose.pitch_deg) || parse_float(&p, &pose.roll_deg))
            bad = 1;
        for (k = 0; k < 16 && !bad; k++)
            bad = parse_float(&p, &pose.modelview[k]) != 0;
        if (bad || !at_end(p)) {
            bench_err(path, ln, "malformed pose (need: idx yaw pitch roll + 16 numbers)");
            err = MBC_BENCH_EFORMAT;
            break;
        }
        if (idx != (long)P.n) {
            bench_err(path, ln, "pose indices must run 0, 1, 2, ...");
            err = MBC_BENCH_ERANGE;
            break;
        }
        if (P.n >= MBC_BENCH_MAX_POSES) {
            bench_err(path, ln, "too many poses");
            err = MBC_BENCH_ERANGE;
            break;
        }
        pose.index = (int)idx;
        if (vec_push(&P, &pose)) {
            bench_err(path, ln, "out of memory");
            err = MBC_BENCH_ENOMEM;
            break;
        }
    }
    if (err == MBC_BENCH_OK && r < 0) {
        bench_err(path, ln + 1, "line too long or read error");
        err = MBC_BENCH_EFORMAT;
    }
    fclose(f);
    if (err == MBC_BENCH_OK && P.n == 0) {
        bench_err(path, 0, "no poses");
        err = MBC_BENCH_EFORMAT;
    }
    if (err != MBC_BENCH_OK) {
        free(P.p);
        return err;
    }
    s->poses = P.p;
    s->pose_count = (int)P.n;
    return MBC_BENCH_OK;
}

/* Matches "key" followed by whitespace at p; returns the rest or NULL. */
static const char *match_key(const char *p, const char *key)
{
    size_t n = strlen(key);
    if (strncmp(p, key, n) != 0 || !(p[n] == '\0' || isspace((unsigned char)p[n])))
        return NULL;
    return p + n;
}

int mbc_bench_load_camera(mbc_bench_scene *s, const char *path)
{
    FILE *f;
    char line[LINE_MAX_LEN];
    long ln = 0;
    int r, err = MBC_BENCH_OK;
    int have_fovy = 0, have_near = 0, have_far = 0;
    double fovy = 0.0, zn = 0.0, zf = 0.0;
    uint8_t clear[3] = {0, 0, 0};

    if (!s || !path)
        return MBC_BENCH_EINVAL;
    s->fovy_deg = s->znear = s->zfar = 0.0;
    memset(s->clear_rgb, 0, sizeof(s->clear_rgb));
    f = open_file(path, "r");
    if (!f)
        return MBC_BENCH_EIO;
    while ((r = read_line(f, line, sizeof(line))) == 1) {
        const char *p = skip_ws(line), *q;
        ln++;
        if (*p == '\0' || *p == '#')
            continue;
        if ((q = match_key(p, "fovy_deg")) != NULL) {
            if (parse_double(&q, &fovy) || !at_end(q)) {
                err = MBC_BENCH_EFORMAT;
                bench_err(path, ln, "malformed fovy_deg");
                break;
            }
            have_fovy = 1;
        } else if ((q = match_key(p, "znear")) != NULL) {
            if (parse_double(&q, &zn) || !at_end(q)) {
                err = MBC_BENCH_EFORMAT;
                bench_err(path, ln, "malformed znear");
                break;
            }
            have_near = 1;
        } else if ((q = match_key(p, "zfar")) != NULL) {
            if (parse_double(&q, &zf) || !at_end(q)) {
                err = MBC_BENCH_EFORMAT;
                bench_err(path, ln, "malformed zfar");
                break;
            }
            have_far = 1;
        } else if ((q = match_key(p, "clear_rgb")) != NULL) {
            long c[3];
            int k, bad = 0;
            for (k = 0; k < 3 && !bad; k++)
                bad = parse_long(&q, &c[k], 0) || c[k] < 0 || c[k] > 255;
            if (bad || !at_end(q)) {
                err = MBC_BENCH_EFORMAT;
                bench_err(path, ln, "malformed clear_rgb (need 3 integers 0..255)");
                break;
            }
            for (k = 0; k < 3; k++)
                clear[k] = (uint8_t)c[k];
        }
        /* sizes, clear_depth, cull, depth_test, texture: informative */
    }
    if (err == MBC_BENCH_OK && r < 0) {
        bench_err(path, ln + 1, "line too long or read error");
        err = MBC_BENCH_EFORMAT;
    }
    fclose(f);
    if (err != MBC_BENCH_OK)
        return err;
    if (!have_fovy || !have_near || !have_far) {
        bench_err(path, 0, "fovy_deg, znear and zfar are required");
        return MBC_BENCH_EFORMAT;
    }
    if (!(fovy > 0.0 && fovy < 180.0) || !(zn > 0.0) || !(zf > zn)) {
        bench_err(path, 0, "need 0 < fovy_deg < 180 and 0 < znear < zfar");
        return MBC_BENCH_ERANGE;
    }
    s->fovy_deg = fovy;
    s->znear = zn;
    s->zfar = zf;
    memcpy(s->clear_rgb, clear, sizeof(clear));
    return MBC_BENCH_OK;
}

void mbc_bench_scene_free(mbc_bench_scene *s)
{
    if (!s)
        return;
    free_obj(s);
    free(s->tex_rgb);
    free(s->poses);
    memset(s, 0, sizeof(*s));
}

int mbc_bench_scene_load(mbc_bench_scene *s, const char *dir)
{
    static const char *const names[4] = {"head.obj", "head.ppm", "poses.txt", "camera.txt"};
    char path[4096];
    int i, err = MBC_BENCH_OK;

    if (!s || !dir) {
        fprintf(stderr, "mbc_bench: scene or directory is NULL\n");
        return MBC_BENCH_EINVAL;
    }
    memset(s, 0, sizeof(*s));
    for (i = 0; i < 4 && err == MBC_BENCH_OK; i++) {
        int n = snprintf(path, sizeof(path), "%s/%s", dir, names[i]);
        if (n < 0 || (size_t)n >= sizeof(path)) {
            fprintf(stderr, "mbc_bench: scene path too long\n");
            err = MBC_BENCH_EINVAL;
            break;
        }
        switch (i) {
        case 0: err = mbc_bench_load_obj(s, path); break;
        case 1: err = mbc_bench_load_ppm(s, path); break;
        case 2: err = mbc_bench_load_poses(s, path); break;
        default: err = mbc_bench_load_camera(s, path); break;
        }
    }
    if (err != MBC_BENCH_OK)
        mbc_bench_scene_free(s);
    return err;
}

int mbc_bench_projection(const mbc_bench_scene *s, int width, int height, float m[16])
{
    double t, r, n, f, aspect;
    int i;

    if (!s || !m || width <= 0 || height <= 0 || !(s->znear > 0.0) || !(s->zfar > s->znear) ||
        !(s->fovy_deg > 0.0 && s->fovy_deg < 180.0))
        return MBC_BENCH_EINVAL;
    n = s->znear;
    f = s->zfar;
    aspect = (double)width / (double)height;
    t = n * tan(s->fovy_deg * BENCH_PI / 360.0);
    r = t * aspect;
    /* glFrustum(-r, r, -t, t, n, f) */
    for (i = 0; i < 16; i++)
        m[i] = 0.0f;
    m[0] = (float)(n / r);
    m[5] = (float)(n / t);
    m[10] = (float)(-(f + n) / (f - n));
    m[11] = -1.0f;
    m[14] = (float)(-2.0 * f * n / (f - n));
    return MBC_BENCH_OK;
}
