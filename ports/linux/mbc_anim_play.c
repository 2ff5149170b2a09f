/* mbc-anim: play an animation script (docs/animation-script.md) through the
 * animation and transformation engines and write the animated mesh of every
 * frame, as OBJ files or as one text dump, so that others can check it.
 *
 *   mbc-anim MODEL.mbm SCRIPT.txt [--fps N] [--frames N | --seconds S]
 *            (--obj-dir DIR | --dump FILE) [--size WxH] [--fovy DEG]
 *            [--near D] [--far F] [--eye X Y Z]
 *
 * Frame k (k = 0 .. N-1) is the state after k engine steps: frame 0 is the
 * rest mesh at time 0. Per frame: mbc_anim_step (k > 0), mbc_anim_deform,
 * pose matrix M = T Rz Rx Ry S of the current pose, camera matrix V and
 * eq 3.4 perspective (include/mbc/transform.h).
 *   OBJ  DIR/frame_NNNNN.obj: "v x y z" = M p (model space after deformation
 *        and global motion, model units), "vn" = the engine's normal turned
 *        by M and renormalised, "f a//a b//b c//c" (1-based, CCW).
 *   dump one text file (see docs/animation-script.md, "mbc-anim output"):
 *        "frame K", "pose rx ry rz tx ty tz s" (binary angles, Q16.16), then
 *        one line per vertex "x y z sx sy sz": M p as Q16.16 integers and
 *        the screen position (Q16.16 pixels, z16), or "x y z - - -" when the
 *        vertex lies nearer than the near plane.
 * Host tool: stdio, heap and double are fine here. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/fixed.h"
#include "mbc/model.h"
#include "mbc/transform.h"
#include "host_util.h"
#include "script.h"

#define MAX_EVENTS 65536
#define MAX_FRAMES 10000000L

static const char *prog = "mbc-anim";

static void usage(FILE *out)
{
    fprintf(out,
            "usage: %s MODEL.mbm SCRIPT.txt [options] (--obj-dir DIR | --dump FILE)\n"
            "Play an animation script through the mbc animation and transformation engines and\n"
            "write the animated mesh of every frame (docs/animation-script.md).\n"
            "\n"
            "  --fps N          frame rate 5..60 (default: the script's 'fps', else 25)\n"
            "  --frames N       write frames 0..N-1 (default: until the script ends and the\n"
            "                   face has returned to rest)\n"
            "  --seconds S      write frames 0..round(S * fps)\n"
            "  --obj-dir DIR    one OBJ per frame: DIR/frame_00000.obj ... (DIR is created)\n"
            "  --dump FILE      one text dump of all frames ('-' = standard output)\n"
            "  --size WxH       viewport for the screen coordinates (default 320x240)\n"
            "  --fovy DEG       vertical field of view (default 30)\n"
            "  --near D --far F view plane and far plane distances (default 4 and 9)\n"
            "  --eye X Y Z      camera position, looking along -z (default 0 0 6)\n"
            "  --help           this text\n"
            "Exit status: 0 done, 1 a file or script error, 2 bad arguments.\n",
            prog);
}

static int bad_arg(const char *fmt, const char *a)
{
    fprintf(stderr, "%s: ", prog);
    fprintf(stderr, fmt, a);
    fprintf(stderr, " (try --help)\n");
    return 2;
}

static int parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == 0 && errno == 0 && isfinite(*v);
}

static int parse_long(const char *s, long *v)
{
    char *end;
    errno = 0;
    *v = strtol(s, &end, 10);
    return end != s && *end == 0 && errno == 0;
}

static int32_t to_q16(double v) { return (int32_t)lround(v * 65536.0); }

typedef struct options {
    const char *model_path, *script_path, *obj_dir, *dump_path;
    long fps, frames;
    double seconds;
    int have_seconds;
    long width, height;
    double fovy, znear, zfar, eye[3];
} options;

static int parse_args(int argc, char **argv, options *o)
{
    int i, npos = 0;
    memset(o, 0, sizeof *o);
    o->frames = -1;
    o->width = 320;
    o->height = 240;
    o->fovy = 30.0;
    o->znear = 4.0;
    o->zfar = 9.0;
    o->eye[2] = 6.0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has_val = i + 1 < argc;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            exit(0);
        } else if (strcmp(a, "--fps") == 0) {
            if (!has_val || !parse_long(argv[++i], &o->fps) || o->fps < MBC_ANIM_MIN_FPS ||
                o->fps > MBC_ANIM_MAX_FPS)
                return bad_arg("--fps needs a whole number 5..60, got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--frames") == 0) {
            if (!has_val || !parse_long(argv[++i], &o->frames) || o->frames < 1 || o->frames > MAX_FRAMES)
                return bad_arg("--frames needs a count 1..10000000, got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--seconds") == 0) {
            if (!has_val || !parse_double(argv[++i], &o->seconds) || o->seconds < 0.0 || o->seconds > 86400.0)
                return bad_arg("--seconds needs a time 0..86400, got '%s'", has_val ? argv[i] : "");
            o->have_seconds = 1;
        } else if (strcmp(a, "--obj-dir") == 0) {
            if (!has_val)
                return bad_arg("%s needs a directory", a);
            o->obj_dir = argv[++i];
        } else if (strcmp(a, "--dump") == 0) {
            if (!has_val)
                return bad_arg("%s needs a file name", a);
            o->dump_path = argv[++i];
        } else if (strcmp(a, "--size") == 0) {
            char x;
            if (!has_val || sscanf(argv[++i], "%ld%c%ld", &o->width, &x, &o->height) != 3 || x != 'x' ||
                o->width < 1 || o->width > 4096 || o->height < 1 || o->height > 4096)
                return bad_arg("--size needs WxH with 1..4096 each, got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--fovy") == 0) {
            if (!has_val || !parse_double(argv[++i], &o->fovy) || o->fovy <= 0.0 || o->fovy >= 180.0)
                return bad_arg("--fovy needs degrees in (0, 180), got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--near") == 0) {
            if (!has_val || !parse_double(argv[++i], &o->znear) || o->znear <= 0.0 || o->znear > 4096.0)
                return bad_arg("--near needs a distance in (0, 4096], got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--far") == 0) {
            if (!has_val || !parse_double(argv[++i], &o->zfar) || o->zfar <= 0.0 || o->zfar > 4096.0)
                return bad_arg("--far needs a distance in (0, 4096], got '%s'", has_val ? argv[i] : "");
        } else if (strcmp(a, "--eye") == 0) {
            int k;
            if (i + 3 >= argc)
                return bad_arg("%s needs three coordinates", a);
            for (k = 0; k < 3; k++)
                if (!parse_double(argv[++i], &o->eye[k]) || fabs(o->eye[k]) > 30000.0)
                    return bad_arg("--eye: bad coordinate '%s'", argv[i]);
        } else if (a[0] == '-' && a[1] != 0) {
            return bad_arg("unknown option '%s'", a);
        } else if (npos == 0) {
            o->model_path = a;
            npos++;
        } else if (npos == 1) {
            o->script_path = a;
            npos++;
        } else {
            return bad_arg("unexpected argument '%s'", a);
        }
    }
    if (npos < 2)
        return bad_arg("%s", npos == 0 ? "missing MODEL.mbm and SCRIPT.txt" : "missing SCRIPT.txt");
    if (!o->obj_dir == !o->dump_path)
        return bad_arg("%s", "give exactly one of --obj-dir DIR and --dump FILE");
    if (o->frames > 0 && o->have_seconds)
        return bad_arg("%s", "give at most one of --frames and --seconds");
    if (o->zfar <= o->znear)
        return bad_arg("%s", "--far must be beyond --near");
    return 0;
}

static int write_obj(const char *dir, uint32_t frame, const mbc_model *m, const mbc_q16_t *world,
                     const int16_t *nrm, const mbc_mat4 *pose)
{
    char path[4096];
    FILE *f;
    uint32_t v, t;
    int ok;
    if ((size_t)snprintf(path, sizeof path, "%s/frame_%05lu.obj", dir, (unsigned long)frame) >= sizeof path) {
        fprintf(stderr, "%s: %s: path too long\n", prog, dir);
        return 1;
    }
    if (!(f = fopen(path, "w"))) {
        fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
        return 1;
    }
    fprintf(f, "# mbc-anim frame %lu of model %s\n", (unsigned long)frame, m->name);
    for (v = 0; v < m->vertex_count; v++)
        fprintf(f, "v %.6f %.6f %.6f\n", world[3 * v] / 65536.0, world[3 * v + 1] / 65536.0,
                world[3 * v + 2] / 65536.0);
    for (v = 0; v < m->vertex_count; v++) {
        double n[3], len;
        int k;
        for (k = 0; k < 3; k++)
            n[k] = (pose->m[k][0] * (double)nrm[3 * v] + pose->m[k][1] * (double)nrm[3 * v + 1] +
                    pose->m[k][2] * (double)nrm[3 * v + 2]);
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0.0)
            fprintf(f, "vn %.6f %.6f %.6f\n", n[0] / len, n[1] / len, n[2] / len);
        else
            fprintf(f, "vn 0 0 0\n");
    }
    for (t = 0; t < m->triangle_count; t++) {
        uint16_t abc[3];
        mbc_model_triangle(m, t, abc);
        fprintf(f, "f %u//%u %u//%u %u//%u\n", abc[0] + 1u, abc[0] + 1u, abc[1] + 1u, abc[1] + 1u,
                abc[2] + 1u, abc[2] + 1u);
    }
    ok = !ferror(f);
    if (fclose(f) != 0 || !ok) {
        fprintf(stderr, "%s: %s: write error\n", prog, path);
        return 1;
    }
    return 0;
}

/* Feed pending events into the engine's queues while they have room. */
static void feed(mbc_anim *a, const mbc_script *s, size_t *next_face, size_t *next_motion)
{
    while (*next_face < s->face_count && mbc_anim_push_face(a, &s->face[*next_face]) == MBC_OK)
        (*next_face)++;
    while (*next_motion < s->motion_count && mbc_anim_push_motion(a, &s->motion[*next_motion]) == MBC_OK)
        (*next_motion)++;
}

static int run(const options *o)
{
    static mbc_face_event face[MAX_EVENTS];
    static mbc_motion_event motion[MAX_EVENTS];
    mbc_script sc;
    mbc_model m;
    mbc_camera cam;
    mbc_persp persp;
    mbc_mat4 view, pm, vm;
    mbc_anim *a = NULL;
    uint8_t *blob = NULL;
    mbc_q16_t *world = NULL;
    FILE *sf = NULL, *dump = NULL;
    size_t len = 0, next_face = 0, next_motion = 0, size;
    uint32_t fps, v;
    long frames, k;
    int rc, status = 1, k3;

    if (!(blob = host_read_file(o->model_path, &len))) {
        fprintf(stderr, "%s: %s: cannot read: %s\n", prog, o->model_path, strerror(errno));
        goto out;
    }
    if ((rc = mbc_model_load(&m, blob, len, 0)) != MBC_OK) {
        fprintf(stderr, "%s: %s: not a usable model: %s\n", prog, o->model_path, mbc_strerror(rc));
        goto out;
    }
    if (!(sf = fopen(o->script_path, "r"))) {
        fprintf(stderr, "%s: %s: cannot open: %s\n", prog, o->script_path, strerror(errno));
        goto out;
    }
    mbc_script_init(&sc, face, MAX_EVENTS, motion, MAX_EVENTS);
    if ((rc = mbc_script_parse_file(&sc, sf, o->script_path, &m)) != MBC_OK) {
        fprintf(stderr, "%s\n", sc.error);
        goto out;
    }
    fps = o->fps ? (uint32_t)o->fps : sc.fps ? sc.fps : 25u;
    if (o->frames > 0)
        frames = o->frames;
    else if (o->have_seconds)
        frames = lround(o->seconds * fps) + 1;
    else /* until the end of the script plus the return to rest, and one frame of margin */
        frames = (long)(((uint64_t)sc.end_ms + MBC_ANIM_DEFAULT_REST_MS) * fps / 1000u) + 2;
    if (frames > MAX_FRAMES)
        frames = MAX_FRAMES;

    size = mbc_anim_size(m.vertex_count, m.triangle_count);
    if (!size || !(a = malloc(size)) || !(world = malloc(3u * m.vertex_count * sizeof *world))) {
        fprintf(stderr, "%s: out of memory\n", prog);
        goto out;
    }
    if ((rc = mbc_anim_init(a, size, &m, fps)) != MBC_OK) {
        fprintf(stderr, "%s: animation engine: %s\n", prog, mbc_strerror(rc));
        goto out;
    }
    for (k3 = 0; k3 < 3; k3++)
        cam.eye_q16[k3] = to_q16(o->eye[k3]);
    cam.yaw = cam.pitch = 0;
    mbc_camera_matrix(&cam, &view);
    rc = mbc_persp_init_fovy(&persp, to_q16(o->znear), to_q16(o->zfar),
                             (mbc_angle_t)lround(o->fovy * 65536.0 / 360.0), (int32_t)o->width,
                             (int32_t)o->height);
    if (rc != MBC_OK) {
        fprintf(stderr, "%s: perspective: %s\n", prog, mbc_strerror(rc));
        goto out;
    }
    if (o->obj_dir && mkdir(o->obj_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "%s: %s: %s\n", prog, o->obj_dir, strerror(errno));
        goto out;
    }
    if (o->dump_path) {
        dump = strcmp(o->dump_path, "-") == 0 ? stdout : fopen(o->dump_path, "w");
        if (!dump) {
            fprintf(stderr, "%s: %s: %s\n", prog, o->dump_path, strerror(errno));
            goto out;
        }
        fprintf(dump, "mbc-anim-dump 1\nmodel %s vertices %u fps %lu frames %ld size %ldx%ld\n", m.name,
                (unsigned)m.vertex_count, (unsigned long)fps, frames, o->width, o->height);
    }
    for (k = 0; k < frames; k++) {
        const mbc_q16_t *pos;
        mbc_pose pose;
        feed(a, &sc, &next_face, &next_motion);
        if (k > 0)
            mbc_anim_step(a);
        mbc_anim_deform(a);
        pos = mbc_anim_positions(a);
        mbc_anim_pose(a, &pose);
        mbc_pose_matrix(&pose, &pm);
        mbc_mat4_mul(&view, &pm, &vm);
        for (v = 0; v < m.vertex_count; v++)
            mbc_mat4_apply(&pm, pos + 3 * v, world + 3 * v);
        if (o->obj_dir) {
            if (write_obj(o->obj_dir, (uint32_t)k, &m, world, mbc_anim_normals_q14(a), &pm))
                goto out;
            continue;
        }
        fprintf(dump, "frame %ld\npose %ld %ld %ld %ld %ld %ld %ld\n", k, (long)pose.rot[0], (long)pose.rot[1],
                (long)pose.rot[2], (long)pose.translate_q16[0], (long)pose.translate_q16[1],
                (long)pose.translate_q16[2], (long)pose.scale_q16);
        for (v = 0; v < m.vertex_count; v++) {
            mbc_q16_t eye[3], sx, sy;
            uint16_t sz;
            const mbc_q16_t *w = world + 3 * v;
            mbc_mat4_apply(&vm, pos + 3 * v, eye);
            if (mbc_project(&persp, eye, &sx, &sy, &sz) == MBC_OK)
                fprintf(dump, "%ld %ld %ld %ld %ld %u\n", (long)w[0], (long)w[1], (long)w[2], (long)sx, (long)sy,
                        (unsigned)sz);
            else
                fprintf(dump, "%ld %ld %ld - - -\n", (long)w[0], (long)w[1], (long)w[2]);
        }
        if (ferror(dump)) {
            fprintf(stderr, "%s: %s: write error\n", prog, o->dump_path);
            goto out;
        }
    }
    if (next_face < sc.face_count || next_motion < sc.motion_count)
        fprintf(stderr, "%s: note: %lu events lie beyond the last frame written\n", prog,
                (unsigned long)(sc.face_count - next_face + sc.motion_count - next_motion));
    status = 0;
out:
    if (dump && dump != stdout && fclose(dump) != 0 && status == 0) {
        fprintf(stderr, "%s: %s: write error\n", prog, o->dump_path);
        status = 1;
    } else if (dump == stdout && fflush(stdout) != 0) {
        status = 1;
    }
    if (sf)
        fclose(sf);
    free(world);
    free(a);
    free(blob);
    return status;
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_args(argc, argv, &o);
    if (rc)
        return rc;
    return run(&o);
}
