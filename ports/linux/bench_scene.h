/* Loader for the shared renderer benchmark scene (../shared/bench/scene):
 *   head.obj     v x y z / vt s t / f a/ta b/tb c/tc (triangles; a/ta/na accepted,
 *                1-based or negative relative indices; other lines ignored)
 *   head.ppm     P6 texture, maxval 255, row 0 = top (= vt t = 1)
 *   poses.txt    "idx yaw pitch roll m0 .. m15" lines (modelview, column-major GL
 *                order); indices must run 0, 1, 2, ...
 *   camera.txt   "fovy_deg F", "znear N", "zfar F" (required), "clear_rgb R G B"
 *                (optional, default 0 0 0); other keys are informative only.
 *
 * Host-only (float). Functions return 0 or a negative MBC_BENCH_E* code and
 * print one line saying which file and line is wrong to stderr.
 */
#ifndef MBC_BENCH_SCENE_H
#define MBC_BENCH_SCENE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum mbc_bench_error {
    MBC_BENCH_OK = 0,
    MBC_BENCH_EINVAL = -1,  /* bad argument */
    MBC_BENCH_EIO = -2,     /* file missing or unreadable */
    MBC_BENCH_EFORMAT = -3, /* malformed content (message names file:line) */
    MBC_BENCH_ENOMEM = -4,  /* allocation failed */
    MBC_BENCH_ERANGE = -5   /* index or value out of range */
};

#define MBC_BENCH_MAX_POSES 10000

typedef struct {
    int index;
    float yaw_deg, pitch_deg, roll_deg;
    float modelview[16];        /* column-major (GL order) */
} mbc_bench_pose;

typedef struct {
    /* Indexed mesh as in the file (0-based). */
    int vert_count, texcoord_count, tri_count;
    float *verts;               /* vert_count * 3 */
    float *texcoords;           /* texcoord_count * 2 (s, t; t = 1 is the top row) */
    int *tri_v;                 /* tri_count * 3 vertex indices */
    int *tri_vt;                /* tri_count * 3 texcoord indices */
    /* The same triangles unindexed (mbc_ref_mesh layout). */
    float *tri_pos;             /* tri_count * 9 */
    float *tri_uv;              /* tri_count * 6 */
    /* Texture. */
    int tex_width, tex_height;
    uint8_t *tex_rgb;           /* tex_width * tex_height * 3, row 0 = top */
    /* Poses. */
    int pose_count;
    mbc_bench_pose *poses;
    /* Camera. */
    double fovy_deg, znear, zfar;
    uint8_t clear_rgb[3];
} mbc_bench_scene;

/* Load all four files from dir. On failure *scene is left zeroed (nothing to
 * free, though mbc_bench_scene_free() on it is harmless). */
int mbc_bench_scene_load(mbc_bench_scene *scene, const char *dir);
void mbc_bench_scene_free(mbc_bench_scene *scene);

/* Individual loaders (fill the corresponding members of scene; on failure
 * those members are zero). */
int mbc_bench_load_obj(mbc_bench_scene *scene, const char *path);
int mbc_bench_load_ppm(mbc_bench_scene *scene, const char *path);
int mbc_bench_load_poses(mbc_bench_scene *scene, const char *path);
int mbc_bench_load_camera(mbc_bench_scene *scene, const char *path);

/* GL projection for an output of width x height, exactly as camera.txt says:
 * glFrustum(-r, r, -t, t, znear, zfar), t = znear * tan(fovy/2), r = t * w / h
 * (computed in double, stored as float, column-major). */
int mbc_bench_projection(const mbc_bench_scene *scene, int width, int height, float m[16]);

#ifdef __cplusplus
}
#endif
#endif
