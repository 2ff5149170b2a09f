/* bench_render: the shared benchmark scene (../shared/bench/scene) through
 * the mbc fixed-point renderer, with PSNR against the OSMesa oracle
 * (ports/linux/ref_render.h). Host tool (float, stdio, heap are fine here).
 *
 *   bench_render [SCENE_DIR] [--size WxH] [--filter nearest|linear]
 *                [--tex 565|888] [--out 565|888] [--band N] [--poses N]
 *                [--no-ref] [--dump DIR] [--quiet] [--min-psnr DB]
 *
 * --min-psnr: exit status 3 when a pose's frame is below DB against the
 * oracle (the conformance check of `make test-scene`, tests/render.mk).
 *
 * Instruction counts: run under callgrind and count only the frame function,
 *   valgrind --tool=callgrind --toggle-collect=bench_frame \
 *            --callgrind-out-file=/tmp/cg.out build/tests/bench_render --no-ref
 * then Ir / poses is the cost of one frame: the fixed-point model-to-eye
 * transform of the 496 vertices, mbc_render_begin/add_mesh/frame (clear,
 * project, cull, clip, sort, rasterise, fill) and, in band mode, the band
 * callback's copy. --toggle-collect=bench_render_only leaves the transform
 * (the transformation engine's job) out. `make -f Makefile -f tests/render.mk render-bench` does
 * this for every size and filter (tests/render.mk).
 *
 * The scene's modelview is OpenGL's (right-handed eye, looking down -z);
 * mbc's eye space is left-handed, looking down +z: z_E = -z_gl, x and y
 * unchanged. The screen position of every point is the same in both, so
 * OpenGL's counter-clockwise front faces are mbc's front faces too. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mbc/error.h"
#include "mbc/render.h"

#include "bench_scene.h"
#include "ref_render.h"

typedef struct bench {
    int w, h, linear, use565, out565, band, poses, quiet;
    const char *dump;
    mbc_bench_scene sc;
    /* mbc mesh */
    int nv, nt;
    int32_t *rest_q16;   /* model space */
    int32_t *eye_q16;
    uint16_t *uv, *tris;
    uint8_t *flags;
    /* fixed-point modelview of the current pose: rotation Q30, translation Q16 */
    int32_t rot_q30[3][3], tr_q16[3];
    /* texture */
    uint8_t *tex888;     /* what the oracle gets (565 expanded when --tex 565) */
    mbc_texture tex;
    /* renderer */
    void *mem;
    mbc_render *r;
    uint8_t *bandbuf[2];
    uint8_t *frame;      /* output, out format */
    mbc_render_params params;
    mbc_render_mesh mesh;
} bench;

static long lround_d(double x) { return (long)floor(x + 0.5); }

/* Per-vertex uv in Q0.16 + per-triangle seam/pole flags from the OBJ's
 * per-corner texture coordinates (lossless for this scene: checked). */
static int build_uv(bench *b)
{
    const mbc_bench_scene *s = &b->sc;
    int i, k, bad = 0;
    int *have = calloc((size_t)s->vert_count, sizeof(int));

    b->uv = calloc((size_t)s->vert_count * 2, sizeof(uint16_t));
    b->flags = calloc((size_t)s->tri_count, 1);
    b->tris = malloc((size_t)s->tri_count * 3 * sizeof(uint16_t));
    if (!have || !b->uv || !b->flags || !b->tris)
        return -1;
    for (i = 0; i < s->tri_count * 3; i++) {
        int v = s->tri_v[i];
        const float *st = s->texcoords + 2 * s->tri_vt[i];
        b->tris[i] = (uint16_t)v;
        if (!have[v] && st[0] < 0.999999f) {
            long vv = lround_d((1.0 - (double)st[1]) * 65536.0);
            b->uv[2 * v] = (uint16_t)(lround_d((double)st[0] * 65536.0) & 0xFFFF);
            b->uv[2 * v + 1] = (uint16_t)(vv > 65535 ? 65535 : vv < 0 ? 0 : vv);
            have[v] = 1;
        }
    }
    for (i = 0; i < s->tri_count; i++) {
        long want[3], got[3];
        int pole = -1;
        for (k = 0; k < 3; k++) {
            int v = s->tri_v[3 * i + k];
            want[k] = lround_d((double)s->texcoords[2 * s->tri_vt[3 * i + k]] * 65536.0);
            got[k] = b->uv[2 * v];
            if (labs(want[k] - got[k]) <= 1) {
            } else if (labs(want[k] - got[k] - 65536) <= 1) {
                b->flags[i] |= (uint8_t)MBC_UV_SEAM(k);
                got[k] += 65536;
            } else {
                pole = k;
            }
        }
        if (pole >= 0) {
            long mean = (got[(pole + 1) % 3] + got[(pole + 2) % 3]) / 2;
            b->flags[i] |= (uint8_t)MBC_UV_POLE(pole);
            if (labs(mean - want[pole]) > 1)
                bad++;
        }
    }
    free(have);
    if (bad)
        fprintf(stderr, "bench_render: %d triangles whose uv the seam/pole flags cannot express\n", bad);
    return 0;
}

static void set_pose(bench *b, const float mv[16])
{
    int r, c;
    /* column-major GL: element (row r, column c) = mv[4 c + r]; eye z flipped */
    for (r = 0; r < 3; r++) {
        double sgn = r == 2 ? -1.0 : 1.0;
        for (c = 0; c < 3; c++)
            b->rot_q30[r][c] = (int32_t)lround_d(sgn * (double)mv[4 * c + r] * 1073741824.0);
        b->tr_q16[r] = (int32_t)lround_d(sgn * (double)mv[12 + r] * 65536.0);
    }
}

/* The transformation engine's job, in fixed point (counted in the frame). */
static void transform(bench *b)
{
    int i, r;
    for (i = 0; i < b->nv; i++) {
        const int32_t *p = b->rest_q16 + 3 * i;
        int32_t *e = b->eye_q16 + 3 * i;
        for (r = 0; r < 3; r++) {
            int64_t acc = (int64_t)b->rot_q30[r][0] * p[0] + (int64_t)b->rot_q30[r][1] * p[1] +
                          (int64_t)b->rot_q30[r][2] * p[2];
            e[r] = (int32_t)((acc + (1 << 29)) >> 30) + b->tr_q16[r];
        }
    }
}

static void band_cb(void *user, unsigned buf, const void *pixels, size_t stride, unsigned y,
                    unsigned lines)
{
    bench *b = user;
    size_t row = (size_t)b->w * (b->out565 ? 2u : 3u);
    unsigned k;
    for (k = 0; k < lines; k++)
        memcpy(b->frame + (size_t)(y + k) * row, (const uint8_t *)pixels + k * stride, row);
    mbc_render_band_done(b->r, buf);
}

/* callgrind's --toggle-collect needs these as real calls */
#if defined(__GNUC__)
#define BENCH_NOINLINE __attribute__((noinline))
#else
#define BENCH_NOINLINE
#endif

/* The renderer's part of a frame (--toggle-collect=bench_render_only). */
BENCH_NOINLINE void bench_render_only(bench *b);
BENCH_NOINLINE void bench_render_only(bench *b)
{
    mbc_render_begin(b->r, &b->params);
    mbc_render_add_mesh(b->r, &b->mesh);
    mbc_render_frame(b->r);
}

/* One frame: what callgrind counts (--toggle-collect=bench_frame). */
BENCH_NOINLINE void bench_frame(bench *b);
BENCH_NOINLINE void bench_frame(bench *b)
{
    transform(b);
    bench_render_only(b);
}

static void to_rgb(const bench *b, uint8_t *rgb)
{
    int i, n = b->w * b->h;
    for (i = 0; i < n; i++) {
        if (b->out565) {
            uint16_t c = ((const uint16_t *)(const void *)b->frame)[i];
            int r5 = c >> 11, g6 = (c >> 5) & 63, b5 = c & 31;
            rgb[3 * i] = (uint8_t)(r5 << 3 | r5 >> 2);
            rgb[3 * i + 1] = (uint8_t)(g6 << 2 | g6 >> 4);
            rgb[3 * i + 2] = (uint8_t)(b5 << 3 | b5 >> 2);
        } else {
            memcpy(rgb + 3 * i, b->frame + 3 * i, 3);
        }
    }
}

/* Squared error over all channels of a frame; differing pixels counted. */
static double sq_err(const uint8_t *a, const uint8_t *c, int n, long *diff_px)
{
    double se = 0;
    int i;
    *diff_px = 0;
    for (i = 0; i < n; i++) {
        int k, d = 0;
        for (k = 0; k < 3; k++) {
            int e = a[3 * i + k] - c[3 * i + k];
            se += (double)e * e;
            d |= e;
        }
        *diff_px += d != 0;
    }
    return se;
}

static double psnr_of(double se, double samples)
{
    return se <= 0 ? (double)INFINITY : 10.0 * log10(255.0 * 255.0 * samples / se);
}

/* The oracle's RGB888 frame as an ideal RGB565 display would show it. */
static void quantise565(uint8_t *rgb, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        uint8_t *p = rgb + 3 * i;
        int r5 = (p[0] * 249 + 1014) >> 11, g6 = (p[1] * 253 + 505) >> 10, b5 = (p[2] * 249 + 1014) >> 11;
        p[0] = (uint8_t)(r5 << 3 | r5 >> 2);
        p[1] = (uint8_t)(g6 << 2 | g6 >> 4);
        p[2] = (uint8_t)(b5 << 3 | b5 >> 2);
    }
}

static int write_ppm(const char *path, const uint8_t *rgb, int w, int h)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    fprintf(f, "P6\n%d %d\n255\n", w, h);
    fwrite(rgb, 1, (size_t)w * h * 3, f);
    return fclose(f);
}

int main(int argc, char **argv)
{
    bench b;
    const char *dir = "../shared/bench/scene";
    int i, use_ref = 1, err;
    mbc_render_config cfg;
    mbc_render_camera cam;
    size_t size;
    mbc_ref_ctx *ref = NULL;
    mbc_ref_view view;
    mbc_ref_mesh rmesh;
    mbc_ref_texture rtex;
    uint8_t *ours = NULL, *theirs = NULL;
    double sum_se = 0, min_psnr = (double)INFINITY, bound = -1.0;
    long sum_diff = 0, identical = 0;

    memset(&b, 0, sizeof(b));
    b.w = 176;
    b.h = 144;
    b.use565 = 1;
    b.out565 = 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &b.w, &b.h) != 2)
                return 1;
        } else if (!strcmp(a, "--filter") && i + 1 < argc) {
            b.linear = !strcmp(argv[++i], "linear");
        } else if (!strcmp(a, "--tex") && i + 1 < argc) {
            b.use565 = !strcmp(argv[++i], "565");
        } else if (!strcmp(a, "--out") && i + 1 < argc) {
            b.out565 = !strcmp(argv[++i], "565");
        } else if (!strcmp(a, "--band") && i + 1 < argc) {
            b.band = atoi(argv[++i]);
        } else if (!strcmp(a, "--poses") && i + 1 < argc) {
            b.poses = atoi(argv[++i]);
        } else if (!strcmp(a, "--dump") && i + 1 < argc) {
            b.dump = argv[++i];
        } else if (!strcmp(a, "--min-psnr") && i + 1 < argc) {
            bound = atof(argv[++i]);
        } else if (!strcmp(a, "--no-ref")) {
            use_ref = 0;
        } else if (!strcmp(a, "--quiet")) {
            b.quiet = 1;
        } else if (a[0] != '-') {
            dir = a;
        } else {
            fprintf(stderr, "usage: bench_render [SCENE] [--size WxH] [--filter nearest|linear] "
                            "[--tex 565|888] [--out 565|888] [--band N] [--poses N] [--no-ref] "
                            "[--dump DIR] [--quiet] [--min-psnr DB]\n");
            return 1;
        }
    }
    if (mbc_bench_scene_load(&b.sc, dir) != MBC_BENCH_OK)
        return 2;
    if (b.poses <= 0 || b.poses > b.sc.pose_count)
        b.poses = b.sc.pose_count;
    if (b.band <= 0 || b.band > b.h)
        b.band = b.h;
    b.nv = b.sc.vert_count;
    b.nt = b.sc.tri_count;
    b.rest_q16 = malloc((size_t)b.nv * 3 * sizeof(int32_t));
    b.eye_q16 = malloc((size_t)b.nv * 3 * sizeof(int32_t));
    for (i = 0; i < b.nv * 3; i++)
        b.rest_q16[i] = (int32_t)lround_d((double)b.sc.verts[i] * 65536.0);
    if (build_uv(&b))
        return 2;

    /* texture: RGB565 (rounded) or RGB888; the oracle gets the same texel values */
    {
        int n = b.sc.tex_width * b.sc.tex_height;
        b.tex888 = malloc((size_t)n * 3);
        if (b.use565) {
            uint16_t *t = malloc((size_t)n * 2);
            for (i = 0; i < n; i++) {
                const uint8_t *p = b.sc.tex_rgb + 3 * i;
                int r5 = (p[0] * 249 + 1014) >> 11, g6 = (p[1] * 253 + 505) >> 10,
                    b5 = (p[2] * 249 + 1014) >> 11;
                t[i] = (uint16_t)(r5 << 11 | g6 << 5 | b5);
                b.tex888[3 * i] = (uint8_t)(r5 << 3 | r5 >> 2);
                b.tex888[3 * i + 1] = (uint8_t)(g6 << 2 | g6 >> 4);
                b.tex888[3 * i + 2] = (uint8_t)(b5 << 3 | b5 >> 2);
            }
            err = mbc_texture_init(&b.tex, t, (unsigned)b.sc.tex_width, (unsigned)b.sc.tex_height,
                                   MBC_PIX_RGB565);
        } else {
            memcpy(b.tex888, b.sc.tex_rgb, (size_t)n * 3);
            err = mbc_texture_init(&b.tex, b.tex888, (unsigned)b.sc.tex_width,
                                   (unsigned)b.sc.tex_height, MBC_PIX_RGB888);
        }
        if (err) {
            fprintf(stderr, "bench_render: texture: %s\n", mbc_strerror(err));
            return 2;
        }
    }

    /* renderer */
    memset(&cfg, 0, sizeof(cfg));
    memset(&cfg, 0, sizeof cfg);
    cfg.width = (uint16_t)b.w;
    cfg.height = (uint16_t)b.h;
    cfg.band_lines = (uint16_t)b.band;
    cfg.max_vertices = (uint16_t)b.nv;
    cfg.max_triangles = (uint16_t)b.nt;
    cfg.format = b.out565 ? MBC_PIX_RGB565 : MBC_PIX_RGB888;
    size = mbc_render_size(cfg.width, cfg.band_lines, cfg.max_vertices, cfg.max_triangles);
    {
        void *mem = malloc(size); /* malloc: aligned for any type */
        err = mbc_render_init(&b.r, mem, size, &cfg);
        if (err) {
            fprintf(stderr, "bench_render: init: %s\n", mbc_strerror(err));
            return 2;
        }
    }
    /* camera.txt: glFrustum(-r, r, -t, t, n, f), t = n tan(fovy / 2), r = t w / h */
    {
        double t = b.sc.znear * tan(b.sc.fovy_deg * 3.14159265358979323846 / 360.0);
        cam.near_q16 = (mbc_q16_t)lround_d(b.sc.znear * 65536.0);
        cam.far_q16 = (mbc_q16_t)lround_d(b.sc.zfar * 65536.0);
        cam.hy_q16 = (mbc_q16_t)lround_d(t * 65536.0);
        cam.hx_q16 = (mbc_q16_t)lround_d(t * b.w / b.h * 65536.0);
        err = MBC_OK;
    }
    if (!err)
        err = mbc_render_set_camera(b.r, &cam);
    if (err) {
        fprintf(stderr, "bench_render: camera: %s\n", mbc_strerror(err));
        return 2;
    }
    b.frame = malloc((size_t)b.w * b.h * 3);
    if (b.band == b.h) {
        err = mbc_render_set_output(b.r, b.frame, NULL, (size_t)b.w * (b.out565 ? 2 : 3), 1, NULL,
                                    NULL);
    } else {
        size_t bs = (size_t)b.w * (b.out565 ? 2 : 3) * (size_t)b.band;
        b.bandbuf[0] = malloc(bs);
        b.bandbuf[1] = malloc(bs);
        err = mbc_render_set_output(b.r, b.bandbuf[0], b.bandbuf[1],
                                    (size_t)b.w * (b.out565 ? 2 : 3), 0, band_cb, &b);
    }
    if (err) {
        fprintf(stderr, "bench_render: output: %s\n", mbc_strerror(err));
        return 2;
    }
    memset(&b.params, 0, sizeof(b.params));
    b.params.texture = &b.tex;
    b.params.flags = b.linear ? MBC_RENDER_BILINEAR : 0;
    memcpy(b.params.clear_rgb, b.sc.clear_rgb, 3);
    memset(&b.mesh, 0, sizeof(b.mesh));
    b.mesh.vertex_count = (uint32_t)b.nv;
    b.mesh.triangle_count = (uint32_t)b.nt;
    b.mesh.pos_q16 = b.eye_q16;
    b.mesh.uv = b.uv;
    b.mesh.tris = b.tris;
    b.mesh.tri_flags = b.flags;

    if (use_ref) {
        if (mbc_ref_init(&ref, b.w, b.h) != MBC_REF_OK)
            return 2;
        memset(&view, 0, sizeof(view));
        view.width = b.w;
        view.height = b.h;
        view.cull_back = 1;
        view.filter_linear = b.linear;
        view.wrap_s_repeat = 1;
        memcpy(view.clear_rgb, b.sc.clear_rgb, 3);
        mbc_bench_projection(&b.sc, b.w, b.h, view.projection);
        rmesh.tri_count = b.sc.tri_count;
        rmesh.pos = b.sc.tri_pos;
        rmesh.uv = b.sc.tri_uv;
        rmesh.rgb = NULL;
        rtex.width = b.sc.tex_width;
        rtex.height = b.sc.tex_height;
        rtex.rgb = b.tex888;
        rtex.cache_key = 1;
        ours = malloc((size_t)b.w * b.h * 3);
        theirs = malloc((size_t)b.w * b.h * 3);
    }
    if (!b.quiet)
        printf("# %dx%d %s tex %s out %s band %d, %d poses%s\n", b.w, b.h,
               b.linear ? "bilinear" : "nearest", b.use565 ? "RGB565" : "RGB888",
               b.out565 ? "RGB565" : "RGB888", b.band, b.poses, use_ref ? "" : " (no oracle)");
    for (i = 0; i < b.poses; i++) {
        set_pose(&b, b.sc.poses[i].modelview);
        bench_frame(&b);
        if (use_ref) {
            double se, p;
            long d;
            memcpy(view.modelview, b.sc.poses[i].modelview, sizeof(view.modelview));
            if (mbc_ref_render(ref, &view, &rmesh, &rtex, theirs) != MBC_REF_OK)
                return 2;
            if (b.out565)
                quantise565(theirs, b.w * b.h);
            to_rgb(&b, ours);
            se = sq_err(ours, theirs, b.w * b.h, &d);
            p = psnr_of(se, 3.0 * b.w * b.h);
            sum_se += se;
            sum_diff += d;
            identical += d == 0;
            if (p < min_psnr)
                min_psnr = p;
            if (!b.quiet)
                printf("pose %2d  psnr %6.2f dB  differing px %ld\n", i, p, d);
            if (b.dump) {
                char path[4096];
                snprintf(path, sizeof(path), "%s/mbc_%03d.ppm", b.dump, i);
                write_ppm(path, ours, b.w, b.h);
                snprintf(path, sizeof(path), "%s/ref_%03d.ppm", b.dump, i);
                write_ppm(path, theirs, b.w, b.h);
            }
        }
    }
    {
        mbc_render_stats st;
        mbc_render_get_stats(b.r, &st);
        printf("# last frame: %u triangles, %u culled, %u rejected, %u clipped, %u kept, %u bands\n",
               st.triangles, st.culled, st.rejected, st.clipped, st.kept, st.bands);
        printf("# renderer memory %zu bytes (band %d lines)\n", size, b.band);
    }
    if (use_ref)
        printf("# mean PSNR %.2f dB (worst frame %.2f), differing pixels %.1f a frame, %ld of %d "
               "frames identical%s\n", psnr_of(sum_se, 3.0 * b.w * b.h * b.poses), min_psnr,
               (double)sum_diff / b.poses, identical, b.poses,
               b.out565 ? " (oracle quantised to RGB565)" : "");
    if (ref)
        mbc_ref_free(ref);
    free(ours);
    free(theirs);
    mbc_bench_scene_free(&b.sc);
    if (use_ref && bound >= 0 && !(min_psnr >= bound)) {
        fprintf(stderr, "bench_render: %dx%d %s: worst frame %.2f dB, below the bound %.1f dB\n", b.w, b.h,
                b.linear ? "bilinear" : "nearest", min_psnr, bound);
        return 3;
    }
    return 0;
}
