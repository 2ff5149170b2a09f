/* mbc-ref-render: render the shared benchmark scene with the OSMesa oracle.
 *
 *   mbc-ref-render SCENE_DIR [--size WxH] [--filter nearest|linear]
 *                  [--pose N|all] [--out DIR] [--format ppm|png] [--no-cull]
 *                  [--repeat K]
 *
 * Defaults: --size 176x144 --filter linear --pose all, wrap s repeat / t clamp,
 * GL_REPLACE, back faces culled (as camera.txt says). With --out, writes
 * DIR/pose_NNN.ppm (or .png; DIR is created if missing). Prints one line per
 * pose with the covered pixel count (pixels != clear colour), then the mean.
 * --repeat K renders each pose K times (for profiling the oracle with
 * callgrind: the texture is uploaded once and only the last repetition is
 * read back, so (Ir(K=2) - Ir(K=1)) / poses = GL cost of one frame including
 * clear, draw and glFinish, without the RGBA->RGB conversion).
 * Exit status: 0 ok, 1 usage, 2 scene/render/write error.
 */
#define _POSIX_C_SOURCE 200112L /* mkdir */

#include "bench_scene.h"
#include "ref_render.h"

#include "image_io.h"

#include <sys/stat.h>
#include <sys/types.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: mbc-ref-render SCENE_DIR [--size WxH] [--filter nearest|linear]\n"
            "                      [--pose N|all] [--out DIR] [--format ppm|png]\n"
            "                      [--no-cull] [--repeat K]\n");
}

static int parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (end == s || *end || errno || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    const char *scene_dir = NULL, *out_dir = NULL, *pose_arg = "all";
    int w = 176, h = 144, filter_linear = 1, png = 0, cull = 1;
    long repeat = 1;
    int i, first, last, rc = 0, err;
    mbc_bench_scene sc;
    mbc_ref_ctx *ctx = NULL;
    mbc_ref_view view;
    mbc_ref_mesh mesh;
    mbc_ref_texture tex;
    uint8_t *frame = NULL;
    double total = 0.0;
    long minc = -1, maxc = -1;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = (i + 1 < argc) ? argv[i + 1] : NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--no-cull")) {
            cull = 0;
        } else if (a[0] == '-' && a[1] == '-') {
            if (!val) {
                fprintf(stderr, "mbc-ref-render: %s needs a value\n", a);
                usage(stderr);
                return 1;
            }
            i++;
            if (!strcmp(a, "--size")) {
                char extra;
                if (sscanf(val, "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0 ||
                    w > 8192 || h > 8192) {
                    fprintf(stderr, "mbc-ref-render: bad --size '%s' (WxH)\n", val);
                    return 1;
                }
            } else if (!strcmp(a, "--filter")) {
                if (!strcmp(val, "nearest"))
                    filter_linear = 0;
                else if (!strcmp(val, "linear"))
                    filter_linear = 1;
                else {
                    fprintf(stderr, "mbc-ref-render: --filter nearest|linear\n");
                    return 1;
                }
            } else if (!strcmp(a, "--pose")) {
                pose_arg = val;
            } else if (!strcmp(a, "--out")) {
                out_dir = val;
            } else if (!strcmp(a, "--format")) {
                if (!strcmp(val, "png"))
                    png = 1;
                else if (!strcmp(val, "ppm"))
                    png = 0;
                else {
                    fprintf(stderr, "mbc-ref-render: --format ppm|png\n");
                    return 1;
                }
            } else if (!strcmp(a, "--repeat")) {
                if (parse_int(val, 1, 1000000, &repeat)) {
                    fprintf(stderr, "mbc-ref-render: bad --repeat '%s'\n", val);
                    return 1;
                }
            } else {
                fprintf(stderr, "mbc-ref-render: unknown option %s\n", a);
                usage(stderr);
                return 1;
            }
        } else if (!scene_dir) {
            scene_dir = a;
        } else {
            fprintf(stderr, "mbc-ref-render: unexpected argument %s\n", a);
            usage(stderr);
            return 1;
        }
    }
    if (!scene_dir) {
        usage(stderr);
        return 1;
    }

    if (mbc_bench_scene_load(&sc, scene_dir) != MBC_BENCH_OK) {
        fprintf(stderr, "mbc-ref-render: cannot load scene from %s\n", scene_dir);
        return 2;
    }
    if (!strcmp(pose_arg, "all")) {
        first = 0;
        last = sc.pose_count - 1;
    } else {
        long p;
        if (parse_int(pose_arg, 0, sc.pose_count - 1, &p)) {
            fprintf(stderr, "mbc-ref-render: --pose must be 'all' or 0..%d\n", sc.pose_count - 1);
            mbc_bench_scene_free(&sc);
            return 1;
        }
        first = last = (int)p;
    }

    memset(&view, 0, sizeof(view));
    view.width = w;
    view.height = h;
    view.cull_back = cull;
    view.filter_linear = filter_linear;
    view.wrap_s_repeat = 1;
    view.wrap_t_repeat = 0;
    view.texture_modulate = 0;
    memcpy(view.clear_rgb, sc.clear_rgb, 3);
    mbc_bench_projection(&sc, w, h, view.projection);
    mesh.tri_count = sc.tri_count;
    mesh.pos = sc.tri_pos;
    mesh.uv = sc.tri_uv;
    mesh.rgb = NULL;
    tex.width = sc.tex_width;
    tex.height = sc.tex_height;
    tex.rgb = sc.tex_rgb;
    tex.cache_key = 1;

    if (out_dir && mkdir(out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "mbc-ref-render: cannot create %s: %s\n", out_dir, strerror(errno));
        mbc_bench_scene_free(&sc);
        return 2;
    }
    frame = malloc((size_t)w * (size_t)h * 3u);
    if (!frame) {
        fprintf(stderr, "mbc-ref-render: out of memory\n");
        mbc_bench_scene_free(&sc);
        return 2;
    }
    err = mbc_ref_init(&ctx, w, h);
    if (err) {
        fprintf(stderr, "mbc-ref-render: renderer init failed: %s\n", mbc_ref_strerror(err));
        free(frame);
        mbc_bench_scene_free(&sc);
        return 2;
    }
    printf("# renderer: %s, depth bits %d, %dx%d, filter %s, %d triangles, %s\n",
           mbc_ref_renderer_name(ctx), mbc_ref_depth_bits(ctx), w, h,
           filter_linear ? "linear" : "nearest", sc.tri_count, cull ? "cull back" : "no cull");
    printf("# pose covered_px\n");
    for (i = first; i <= last; i++) {
        long k, covered;
        memcpy(view.modelview, sc.poses[i].modelview, sizeof(view.modelview));
        for (k = 0; k < repeat; k++) {
            /* read back only once: extra repetitions measure GL alone */
            err = mbc_ref_render(ctx, &view, &mesh, &tex, k == repeat - 1 ? frame : NULL);
            if (err)
                break;
        }
        if (err) {
            fprintf(stderr, "mbc-ref-render: pose %d: %s\n", i, mbc_ref_strerror(err));
            rc = 2;
            break;
        }
        covered = mbc_ref_count_covered(frame, w, h, view.clear_rgb);
        printf("%d %ld\n", i, covered);
        total += (double)covered;
        if (minc < 0 || covered < minc)
            minc = covered;
        if (covered > maxc)
            maxc = covered;
        if (out_dir) {
            char path[4096];
            int n = snprintf(path, sizeof(path), "%s/pose_%03d.%s", out_dir, i, png ? "png" : "ppm");
            if (n < 0 || (size_t)n >= sizeof(path)) {
                fprintf(stderr, "mbc-ref-render: output path too long\n");
                rc = 2;
                break;
            }
            if ((png ? img_write_png(path, frame, w, h) : img_write_ppm(path, frame, w, h)) != 0) {
                rc = 2;
                break;
            }
        }
    }
    if (rc == 0)
        printf("# mean %.1f px over %d poses (min %ld, max %ld)\n", total / (last - first + 1),
               last - first + 1, minc, maxc);
    mbc_ref_free(ctx);
    free(frame);
    mbc_bench_scene_free(&sc);
    return rc;
}
