/* The renderer built with a one-entry set-up cache (tests/render_cache.mk:
 * -DMBC_RENDER_SETUP_CACHE=1, so it overflows at every band boundary that
 * more than one triangle crosses): a dense textured, lit sphere in bands of
 * 1 to 16 lines gives the whole frame's pixels, and the set-up count shows
 * the cache both hit and overflowed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "test_render_common.h"

#define W 64
#define H 300

static void draw(tr_ctx *c, const tr_mesh *m, const int32_t *eye, const uint16_t *uv,
                 const int16_t *nrm, const mbc_texture *tex)
{
    mbc_render_camera cam = tr_camera(W, H, 2.0, 9.0, 50.0);
    mbc_render_params p;
    mbc_render_mesh mesh;
    memset(&p, 0, sizeof p);
    p.texture = tex;
    p.flags = MBC_RENDER_LIGHT;
    p.light_dir_q14[2] = -16384;
    p.ambient = 80;
    p.diffuse = 175;
    assert_int_equal(mbc_render_set_camera(c->r, &cam), MBC_OK);
    assert_int_equal(mbc_render_begin(c->r, &p), MBC_OK);
    memset(&mesh, 0, sizeof mesh);
    mesh.vertex_count = (uint32_t)m->nv;
    mesh.triangle_count = (uint32_t)m->nt;
    mesh.pos_q16 = eye;
    mesh.normal_q14 = nrm;
    mesh.uv = uv;
    mesh.tris = m->tris;
    assert_int_equal(mbc_render_add_mesh(c->r, &mesh), MBC_OK);
    assert_int_equal(mbc_render_frame(c->r), MBC_OK);
}

static void test_one_entry_cache(void **state)
{
    static const int bands[] = {1, 2, 5, 16};
    static uint16_t texels[64 * 32];
    tr_mesh m = tr_uv_sphere(24, 48, 1.0, 1.6, 1.0);
    tr_pose ps = tr_pose_make(20, 35, 0, 0, 0, 4.0);
    int32_t *eye = tr_eye_q16(&m, &ps);
    uint16_t *uv = malloc(4u * (size_t)m.nv);
    int16_t *nrm = malloc(6u * (size_t)m.nv);
    mbc_texture tex;
    tr_ctx whole;
    mbc_render_stats sw;
    int i, b;
    (void)state;
    assert_int_equal(MBC_RENDER_SETUP_CACHE, 1);
    for (i = 0; i < 64 * 32; i++)
        texels[i] = (uint16_t)(i * 2654435761u >> 16);
    for (i = 0; i < m.nv; i++) {
        uv[2 * i] = (uint16_t)(i * 977u);
        uv[2 * i + 1] = (uint16_t)(i * 331u);
        nrm[3 * i] = (int16_t)((i * 37) % 16384 - 8192);
        nrm[3 * i + 1] = (int16_t)((i * 91) % 8192);
        nrm[3 * i + 2] = -12000;
    }
    assert_int_equal(mbc_texture_init(&tex, texels, 64, 32, MBC_PIX_RGB565), MBC_OK);
    assert_int_equal(tr_open(&whole, W, H, H, MBC_PIX_RGB565, m.nv, m.nt), MBC_OK);
    draw(&whole, &m, eye, uv, nrm, &tex);
    mbc_render_get_stats(whole.r, &sw);
    assert_true(sw.kept > 300);
    for (b = 0; b < 4; b++) {
        tr_ctx c;
        mbc_render_stats st;
        assert_int_equal(tr_open(&c, W, H, bands[b], MBC_PIX_RGB565, m.nv, m.nt), MBC_OK);
        draw(&c, &m, eye, uv, nrm, &tex);
        mbc_render_get_stats(c.r, &st);
        printf("# %d-line bands: %u set-ups, whole frame %u\n", bands[b], (unsigned)st.setups,
               (unsigned)sw.setups);
        assert_memory_equal(c.frame, whole.frame, (size_t)W * H * 2);
        assert_true(st.setups > sw.setups);          /* the one entry overflowed */
        tr_close(&c);
    }
    tr_close(&whole);
    free(eye);
    free(uv);
    free(nrm);
    tr_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_entry_cache),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
