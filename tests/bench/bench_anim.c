/* Benchmark (not a test): instructions per frame of animation +
 * transformation for the generic head with all its AUs active. Run under
 * callgrind with --toggle-collect=bench_frame; prints the frame count. */
#include <stdio.h>
#include <stdlib.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/transform.h"
#include "support/testutil.h"

#define FRAMES 100

static mbc_q16_t eye_xyz[3 * MBC_MODEL_MAX_VERTICES];

/* One frame: eq 6.1-6.2 for every AU, deformation + normals, modelling and
 * viewing transform of every vertex, eq 3.4 projection. */
__attribute__((noinline)) void bench_frame(mbc_anim *a, const mbc_mat4 *view, const mbc_persp *p, uint32_t nv);
__attribute__((noinline)) void bench_frame(mbc_anim *a, const mbc_mat4 *view, const mbc_persp *p, uint32_t nv)
{
    mbc_pose pose;
    mbc_mat4 model, mv;
    const mbc_q16_t *pos;
    uint32_t i;
    mbc_anim_step(a);
    mbc_anim_deform(a);
    mbc_anim_pose(a, &pose);
    mbc_pose_matrix(&pose, &model);
    mbc_mat4_mul(view, &model, &mv);
    pos = mbc_anim_positions(a);
    for (i = 0; i < nv; i++) {
        mbc_q16_t x, y;
        uint16_t z;
        mbc_mat4_apply(&mv, pos + 3 * i, eye_xyz + 3 * i);
        (void)mbc_project(p, eye_xyz + 3 * i, &x, &y, &z);
    }
}

int main(int argc, char **argv)
{
    char path[512];
    size_t len;
    uint8_t *buf = tu_read_file(argc > 1 ? argv[1] : tu_model_path("generic_head.mbm", path, sizeof path), &len);
    mbc_model m;
    mbc_anim *a;
    mbc_camera cam = { { 0, 0, 6 * 65536 }, 0, 0 };
    mbc_mat4 view;
    mbc_persp p;
    mbc_motion_event turn;
    uint32_t i, f;
    int err;
    if (!buf || (err = mbc_model_load(&m, buf, len, 0)) != MBC_OK) {
        fprintf(stderr, "bench_anim: cannot load the model\n");
        return 1;
    }
    a = malloc(mbc_anim_size(m.vertex_count, m.triangle_count));
    if (!a || mbc_anim_init(a, mbc_anim_size(m.vertex_count, m.triangle_count), &m, 25) != MBC_OK)
        return 1;
    /* every AU travels between its min and max, so all 27 are active every frame */
    for (i = 0; i < m.au_count; i++) {
        mbc_au_info au;
        mbc_face_event e = { 0, 4000, 0, MBC_FACE_AU, 0, 0, 0 };
        mbc_model_au(&m, i, &au);
        e.index = (uint16_t)i;
        e.value_q16 = (i & 1 ? au.min_pct : au.max_pct) * 65536;
        mbc_anim_push_face(a, &e);
    }
    mbc_pose_identity(&turn.from);
    mbc_pose_identity(&turn.to);
    turn.start_ms = 0;
    turn.duration_ms = 4000;
    turn.mask = MBC_MOTION_ROT_Y | MBC_MOTION_ROT_X;
    turn.from.rot[1] = -3641;            /* -20 degrees */
    turn.to.rot[1] = 3641;
    turn.to.rot[0] = 1820;
    mbc_anim_push_motion(a, &turn);
    mbc_camera_matrix(&cam, &view);
    mbc_persp_init_fovy(&p, 4 * 65536, 9 * 65536, 5461 /* 30 degrees */, 176, 144);
    for (f = 0; f < FRAMES; f++)
        bench_frame(a, &view, &p, m.vertex_count);
    printf("FRAMES %d\nvertices %u triangles %u aus %u\n", FRAMES, m.vertex_count, m.triangle_count, m.au_count);
    free(a);
    free(buf);
    return 0;
}
