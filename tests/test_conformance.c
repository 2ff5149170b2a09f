/* Conformance of the rendering engine on the generic head (issue 4), and on
 * CANDIDE-3 where ../shared/data has it (an open mask: a rim, a mouth slit):
 * the fixed-point receiver (animation, transformation, rasteriser) against
 * the OSMesa oracle fed the same eye-space triangles, spherical texture
 * coordinates (seam and pole corrections applied), camera and filter, for
 * neutral and every expression at the head orientations of SPEC 6.4.
 * PSNR over the whole frame: >= 40 dB nearest, >= 45 dB bilinear. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "mbc/anim.h"
#include "mbc/error.h"
#include "mbc/model.h"
#include "mbc/render.h"
#include "mbc/transform.h"
#include "ref_render.h"
#include "support/testutil.h"

#define W 176
#define H 144
#define TW 256
#define TH 128
#define MIN_PSNR_NEAREST 40.0
#define MIN_PSNR_BILINEAR 45.0

static const int orientations[5][3] = { { 0, 0, 0 }, { -10, -20, 5 }, { -10, 0, 0 }, { 10, 0, 0 }, { 5, -5, 5 } };
static const uint8_t clear_rgb[3] = { 20, 24, 32 };

typedef struct fixture {
    const char *name;
    long min_covered;                   /* pixels the oracle's frame must cover */
    uint8_t *blob;
    mbc_model m;
    mbc_anim *anim;
    size_t anim_size;
    mbc_render *r;
    void *render_mem;
    mbc_render_camera cam;
    mbc_ref_ctx *ref;
    uint8_t texels[TW * TH * 3];
    mbc_texture tex;
    uint16_t *tris, *uv;
    uint8_t *flags;
    mbc_q16_t *eye;
    uint8_t ours[W * H * 3], theirs[W * H * 3];
    float *gl_pos, *gl_uv;
} fixture;

/* Skin-like base with eye-, brow- and lip-like detail: smooth regions and
 * sharp edges, as a painted face texture has. */
static void make_texture(uint8_t *t)
{
    int x, y;
    for (y = 0; y < TH; y++)
        for (x = 0; x < TW; x++) {
            uint8_t *p = t + 3 * (y * TW + x);
            int band = ((x / 16) + (y / 16)) & 1;
            p[0] = (uint8_t)(190 + 40 * band + (x & 15));
            p[1] = (uint8_t)(140 + (y * 60) / TH);
            p[2] = (uint8_t)(110 + 30 * (((x >> 3) ^ (y >> 3)) & 1));
        }
}

static int setup_model(void **state, const char *file, const char *name, long min_covered)
{
    char path[512];
    size_t len, rsize;
    mbc_render_config rc;
    mbc_q16_t centre[3];
    uint32_t i;
    fixture *f;
    if (!tu_file_exists(tu_model_path(file, path, sizeof path)))
        return -1;
    f = calloc(1, sizeof *f);
    f->name = name;
    f->min_covered = min_covered;
    f->blob = tu_read_file(path, &len);
    assert_int_equal(mbc_model_load(&f->m, f->blob, len, 0), MBC_OK);
    f->anim_size = mbc_anim_size(f->m.vertex_count, f->m.triangle_count);
    f->anim = malloc(f->anim_size);
    memset(&rc, 0, sizeof rc);
    rc.width = W;
    rc.height = H;
    rc.band_lines = H;
    rc.max_vertices = f->m.vertex_count;
    rc.max_triangles = f->m.triangle_count;
    rc.format = MBC_PIX_RGB888;
    rsize = mbc_render_size(W, H, f->m.vertex_count, f->m.triangle_count);
    f->render_mem = malloc(rsize);
    assert_int_equal(mbc_render_init(&f->r, f->render_mem, rsize, &rc), MBC_OK);
    assert_int_equal(mbc_render_camera_fovy(&f->cam, 4 * 65536, 9 * 65536, mbc_deg_to_angle(30 * 65536), W, H),
                     MBC_OK);
    assert_int_equal(mbc_render_set_camera(f->r, &f->cam), MBC_OK);
    assert_int_equal(mbc_render_set_output(f->r, f->ours, NULL, W * 3, 1, NULL, NULL), MBC_OK);
    make_texture(f->texels);
    assert_int_equal(mbc_texture_init(&f->tex, f->texels, TW, TH, MBC_PIX_RGB888), MBC_OK);
    f->tris = malloc(6u * f->m.triangle_count);
    f->flags = malloc(f->m.triangle_count);
    f->uv = malloc(4u * f->m.vertex_count);
    f->eye = malloc(12u * f->m.vertex_count);
    f->gl_pos = malloc(36u * f->m.triangle_count);
    f->gl_uv = malloc(24u * f->m.triangle_count);
    for (i = 0; i < f->m.triangle_count; i++)
        mbc_model_triangle(&f->m, i, f->tris + 3 * i);
    /* texture coordinates from the rest mesh, as the decoder computes them */
    assert_int_equal(mbc_anim_init(f->anim, f->anim_size, &f->m, 25), MBC_OK);
    mbc_model_centre(&f->m, centre);
    assert_int_equal(mbc_sphere_uv(mbc_anim_positions(f->anim), f->m.vertex_count, centre, f->tris,
                                   f->m.triangle_count, f->uv, f->flags), MBC_OK);
    if (mbc_ref_init(&f->ref, W, H) != 0) {
        free(f);
        return -1;
    }
    *state = f;
    return 0;
}

static int setup_head(void **state) { return setup_model(state, "generic_head.mbm", "generic head", 3000); }
static int setup_candide(void **state) { return setup_model(state, "candide3.mbm", "CANDIDE-3", 2500); }

static int teardown(void **state)
{
    fixture *f = *state;
    mbc_ref_free(f->ref);
    free(f->gl_pos);
    free(f->gl_uv);
    free(f->eye);
    free(f->uv);
    free(f->flags);
    free(f->tris);
    free(f->render_mem);
    free(f->anim);
    free(f->blob);
    free(f);
    return 0;
}

/* The oracle's inputs: eye space back to GL's (z towards the viewer) and
 * per-corner texture coordinates with the seam and pole corrections. */
static void oracle_mesh(fixture *f, mbc_ref_mesh *mesh)
{
    uint32_t t;
    int k;
    for (t = 0; t < f->m.triangle_count; t++) {
        double u[3], v[3];
        unsigned pole = (f->flags[t] & MBC_UV_POLE_MASK) >> 3;
        for (k = 0; k < 3; k++) {
            uint16_t vi = f->tris[3 * t + (unsigned)k];
            const mbc_q16_t *p = f->eye + 3u * vi;
            f->gl_pos[9 * t + 3 * (unsigned)k] = (float)(p[0] / 65536.0);
            f->gl_pos[9 * t + 3 * (unsigned)k + 1] = (float)(p[1] / 65536.0);
            f->gl_pos[9 * t + 3 * (unsigned)k + 2] = (float)(-p[2] / 65536.0);
            u[k] = f->uv[2u * vi] / 65536.0 + ((f->flags[t] & MBC_UV_SEAM(k)) ? 1.0 : 0.0);
            v[k] = f->uv[2u * vi + 1] / 65536.0;
        }
        if (pole) {
            unsigned c = pole - 1;
            u[c] = (u[(c + 1) % 3] + u[(c + 2) % 3]) / 2.0;
        }
        for (k = 0; k < 3; k++) {
            f->gl_uv[6 * t + 2 * (unsigned)k] = (float)u[k];
            f->gl_uv[6 * t + 2 * (unsigned)k + 1] = (float)(1.0 - v[k]);
        }
    }
    mesh->tri_count = (int)f->m.triangle_count;
    mesh->pos = f->gl_pos;
    mesh->uv = f->gl_uv;
    mesh->rgb = NULL;
}

static double render_case(fixture *f, int fep, const int deg[3], int bilinear)
{
    static const mbc_camera camera = { { 0, 0, 406323 /* 6.2 */ }, 0, 0 };
    mbc_render_params rp;
    mbc_render_mesh mesh;
    mbc_ref_view view;
    mbc_ref_mesh rmesh;
    mbc_ref_texture rtex;
    mbc_mat4 vm, pm, mv;
    mbc_pose pose;
    const mbc_q16_t *pos;
    double se = 0;
    uint32_t i;
    int k;
    assert_int_equal(mbc_anim_init(f->anim, f->anim_size, &f->m, 25), MBC_OK);
    if (fep >= 0) {
        mbc_face_event e = { 0, 0, 60000, MBC_FACE_FEP, 0, 0, 100 * 65536 };
        e.index = (uint16_t)fep;
        assert_int_equal(mbc_anim_push_face(f->anim, &e), MBC_OK);
    }
    mbc_anim_step(f->anim);
    mbc_anim_step(f->anim);
    mbc_anim_deform(f->anim);
    pos = mbc_anim_positions(f->anim);
    mbc_pose_identity(&pose);
    for (k = 0; k < 3; k++)
        pose.rot[k] = mbc_deg_to_angle(deg[k] * 65536);
    mbc_pose_matrix(&pose, &pm);
    mbc_camera_matrix(&camera, &vm);
    mbc_mat4_mul(&vm, &pm, &mv);
    for (i = 0; i < f->m.vertex_count; i++)
        mbc_mat4_apply(&mv, pos + 3 * i, f->eye + 3 * i);
    /* ours */
    memset(&rp, 0, sizeof rp);
    rp.texture = &f->tex;
    rp.flags = bilinear ? MBC_RENDER_BILINEAR : 0u;
    memcpy(rp.clear_rgb, clear_rgb, 3);
    assert_int_equal(mbc_render_begin(f->r, &rp), MBC_OK);
    memset(&mesh, 0, sizeof mesh);
    mesh.vertex_count = f->m.vertex_count;
    mesh.triangle_count = f->m.triangle_count;
    mesh.pos_q16 = f->eye;
    mesh.uv = f->uv;
    mesh.tris = f->tris;
    mesh.tri_flags = f->flags;
    assert_int_equal(mbc_render_add_mesh(f->r, &mesh), MBC_OK);
    assert_int_equal(mbc_render_frame(f->r), MBC_OK);
    /* the oracle */
    memset(&view, 0, sizeof view);
    view.width = W;
    view.height = H;
    mbc_ref_identity(view.modelview);
    mbc_ref_frustum(view.projection, -f->cam.hx_q16 / 65536.0, f->cam.hx_q16 / 65536.0, -f->cam.hy_q16 / 65536.0,
                    f->cam.hy_q16 / 65536.0, f->cam.near_q16 / 65536.0, f->cam.far_q16 / 65536.0);
    view.cull_back = 1;
    view.filter_linear = bilinear;
    view.wrap_s_repeat = 1;
    view.wrap_t_repeat = 0;
    view.texture_modulate = 0;
    memcpy(view.clear_rgb, clear_rgb, 3);
    oracle_mesh(f, &rmesh);
    rtex.width = TW;
    rtex.height = TH;
    rtex.rgb = f->texels;
    rtex.cache_key = 1;
    assert_int_equal(mbc_ref_render(f->ref, &view, &rmesh, &rtex, f->theirs), 0);
    for (i = 0; i < W * H * 3; i++) {
        double d = (double)f->ours[i] - f->theirs[i];
        se += d * d;
    }
    /* the head must be on the picture: a frame of background matches trivially
     * (the head covers 4,960-5,200 pixels here, CANDIDE's mask 2,980-3,450) */
    assert_true(mbc_ref_count_covered(f->theirs, W, H, clear_rgb) > f->min_covered);
    return se == 0 ? 99.0 : 10.0 * log10(255.0 * 255.0 * W * H * 3 / se);
}

static void run_all(void **state, int bilinear, double min_psnr)
{
    fixture *f = *state;
    double worst = 1e9, sum = 0;
    int e, o, n = 0;
    for (e = -1; e < (int)f->m.fep_count; e++)
        for (o = 0; o < 5; o++) {
            double p = render_case(f, e, orientations[o], bilinear);
            worst = p < worst ? p : worst;
            sum += p;
            n++;
        }
    printf("# %s, %d expressions x 5 orientations, %s: PSNR vs OSMesa mean %.2f dB, worst %.2f dB "
           "(bound %.0f dB)\n", f->name, (int)f->m.fep_count + 1, bilinear ? "bilinear" : "nearest", sum / n,
           worst, min_psnr);
    assert_true(worst >= min_psnr);
}

static void test_nearest(void **state) { run_all(state, 0, MIN_PSNR_NEAREST); }
static void test_bilinear(void **state) { run_all(state, 1, MIN_PSNR_BILINEAR); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nearest),
        cmocka_unit_test(test_bilinear),
    };
    char path[512];
    int failed;
    if (!tu_file_exists(tu_model_path("generic_head.mbm", path, sizeof path))) {
        printf("test_conformance: no generic_head.mbm (make models): skipped\n");
        return 0;
    }
    failed = cmocka_run_group_tests_name("generic head", tests, setup_head, teardown);
    if (!tu_file_exists(tu_model_path("candide3.mbm", path, sizeof path))) {
        printf("test_conformance: no candide3.mbm (../shared/data/candide3.wfm absent): CANDIDE-3 skipped\n");
        return failed;
    }
    return failed + cmocka_run_group_tests_name("CANDIDE-3", tests, setup_candide, teardown);
}
